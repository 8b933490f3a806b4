#include "ballast/output/crush_output.h"

#include <filesystem>

#include "ballast/output/curve_files.h"
#include "ballast/shape/io/atomic_file.h"
#include "ballast/shape/report/plot.h"

namespace ballast::output {

nlohmann::json write_crush_test_outputs(const std::string& dir, const sim::CrushTestSettings& s, const sim::CrushTestResult& r,
                                        const std::string& source, bool plot) {
  std::filesystem::create_directories(dir);
  write_curve_csv(dir + "/force_displacement.csv", r.test);
  write_events_csv(dir + "/events.csv", r.test);
  if (plot) {
    report::Plot pl;
    pl.title = "Single-rock crush test";
    pl.xlabel = "plate displacement (mm)";
    pl.ylabel = "force on the plate (kN)";
    report::Series curve;
    curve.title = "force";
    for (const sim::CurveSample& c : r.test.curve) {
      curve.x.push_back(1e3 * c.plate_m);
      curve.y.push_back(1e-3 * c.force_N);
    }
    report::Series br;
    br.title = "break";
    br.style = report::Series::Style::points;
    br.color = "#d62728";
    for (const sim::BreakRecord& b : r.test.breaks) {
      br.x.push_back(1e3 * b.plate_m);
      br.y.push_back(1e-3 * b.force_N);
    }
    pl.series.push_back(curve);
    if (!br.x.empty()) pl.series.push_back(br);
    const std::string svg = report::render_svg(pl);
    io::write_file_atomically(dir + "/force_displacement.svg", [&](std::ostream& os) { os << svg; });
  }
  nlohmann::json sum;
  sum["tool"] = "ballast crush-test";
  sum["tool_version"] = BALLAST_VERSION;
  sum["settings"] = sim::to_json(s);
  sum["settings"]["max_displacement_used_m"] = r.max_displacement_m;
  sum["units"] = "SI; displacement = plate travel from touching the rock, force = on the plate (compression positive)";
  sum["rock"] = {{"source", source},
                 {"volume_m3", r.rock_volume_m3},
                 {"r_eq_m", r.rock_r_eq_m},
                 {"faces", r.rock_faces},
                 {"mass_kg", r.rock_mass_kg},
                 {"strength_uniaxial_Pa", r.rock_strength_uniaxial_Pa}};
  sum["dt_s"] = r.test.dt_s;
  sum["steps"] = r.test.steps;
  sum["peak_force_N"] = r.test.peak_force_N;
  sum["max_displacement_m"] = r.test.max_plate_m;
  sum["max_crosshead_displacement_m"] = r.test.max_crosshead_m;
  sum["breaks"] = r.test.breaks.size();
  sum["fragments_final"] = r.fragments_final;
  sum["volume_final_m3"] = r.volume_final_m3;
  sum["volume_relative_change"] = (r.volume_final_m3 - r.rock_volume_m3) / r.rock_volume_m3;
  sum["wall_s"] = r.test.wall_s;
  sum["notices"] = r.test.notices;
  io::write_file_atomically(dir + "/summary.json", [&](std::ostream& os) { os << sum.dump(2) << '\n'; });
  return sum;
}

}  // namespace ballast::output
