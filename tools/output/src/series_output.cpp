#include "ballast/output/series_output.h"

#include <sstream>

#include "ballast/output/hummel_output.h"
#include "ballast/shape/io/atomic_file.h"
#include "ballast/shape/report/html.h"
#include "ballast/shape/report/plot.h"
#include "ballast/sim/analysis/curves.h"

namespace ballast::output {
namespace {

std::string num(double v, int precision) {
  std::ostringstream o;
  o.precision(precision);
  o << v;
  return o.str();
}

}  // namespace

nlohmann::json write_hummel_series(const std::string& dir, const std::vector<sim::HummelRun>& seeds, const sim::HummelRun* speed_check,
                                   const sim::HummelSettings& s, const sim::CurveComparison& cmp, const nlohmann::json& comparison) {
  const char* colours[] = {"#1f77b4", "#2ca02c", "#9467bd", "#8c564b", "#e377c2", "#17becf", "#bcbd22", "#ff7f0e"};
  std::vector<report::Plot> plots;
  std::ostringstream tables;
  const auto& peaks = comparison.at("peaks");
  for (size_t p = 0; p < peaks.size(); ++p) {
    const nlohmann::json& j = peaks[p];
    const double peak = j["peak_force_target_N"].get<double>();
    std::vector<std::vector<std::string>> cells;
    for (const auto& r : j["rows"])
      cells.push_back({report::html_escape(r["label"].get<std::string>()), num(1e-3 * r["peak_force_N"].get<double>(), 4),
                       num(1e3 * r["max_displacement_from_seating_m"].get<double>(), 4),
                       num(1e3 * r["permanent_displacement_from_seating_m"].get<double>(), 4), num(r["breaks"].get<double>(), 3),
                       num(r["loading_work_J"].get<double>(), 4), num(r["passing_22mm_gain_percent_points"].get<double>(), 3),
                       "<a href=\"" + report::html_escape(r["directory"].get<std::string>() + "/" + peak_dir_name(peak)) +
                           "/summary.json\">summary</a>"});
    auto msrow = [&](const char* what, const char* which) {
      auto v = [&](const char* key, double scale, int prec) { return num(scale * j[key][which].get<double>(), prec); };
      cells.push_back({what, v("peak_force_N", 1e-3, 4), v("max_displacement_from_seating_m", 1e3, 4),
                       v("permanent_displacement_from_seating_m", 1e3, 4), v("breaks", 1, 3), v("loading_work_J", 1, 4),
                       v("passing_22mm_gain_percent_points", 1, 3), ""});
    };
    msrow("mean over seeds", "mean");
    msrow("standard deviation over seeds", "sd");
    const auto& between = j["rms_force_difference_between_seeds_N"];
    tables << "<h2>Peak " << num(1e-3 * peak, 4) << " kN</h2>"
           << report::html_table({"run", "peak reached (kN)", "max displacement (mm)", "permanent (mm)", "breaks",
                                  "loading work (J)", "passing 22 mm gain (points)", "outputs"},
                                 cells, 1, 7)
           << "<p>RMS force difference on the loading branch (0 to " << num(1e3 * j["compared_range_m"].get<double>(), 3)
           << " mm from seating) between two seeds: " << num(1e-3 * between["rms_over_pairs"].get<double>(), 3) << " kN (RMS over "
           << seeds.size() * (seeds.size() - 1) / 2 << " pairs; " << num(1e-3 * between["min"].get<double>(), 3) << " to "
           << num(1e-3 * between["max"].get<double>(), 3) << " kN).";
    if (j.contains("speed_check")) {
      const auto& sc = j["speed_check"];
      tables << " " << report::html_escape(sc["label"].get<std::string>()) << " against "
             << report::html_escape(sc["compared_with"].get<std::string>()) << ": "
             << num(1e-3 * sc["rms_force_difference_N"].get<double>(), 3) << " kN, "
             << (sc["quasi_static"].get<bool>() ? "less than between seeds: the loading is quasi-static."
                                                 : "<b>not less than between seeds: the loading is not quasi-static at this speed.</b>");
    }
    tables << "</p>%%PLOT" << p << "%%";
    report::Plot fd;
    fd.title = "Force on the plate, peak " + num(1e-3 * peak, 4) + " kN";
    fd.xlabel = "plate displacement from the seating load (mm)";
    fd.ylabel = "force (kN)";
    fd.width_px = 640;
    fd.height_px = 380;
    auto add = [&](const sim::HummelRun& r, const std::string& colour, double width) {
      const sim::Branch b = sim::loading_branch(r.result.peaks[p].test.curve, cmp.seating_fraction * peak);
      report::Series sr;
      sr.title = r.label;
      sr.color = colour;
      sr.line_width = width;
      for (size_t k = 0; k < b.all_d.size(); ++k) {
        sr.x.push_back(1e3 * b.all_d[k]);
        sr.y.push_back(1e-3 * b.all_f[k]);
      }
      fd.series.push_back(std::move(sr));
    };
    for (size_t k = 0; k < seeds.size(); ++k) add(seeds[k], colours[k % 8], 1.2);
    if (speed_check) add(*speed_check, "#000000", 2.0);
    plots.push_back(std::move(fd));
  }
  const auto svgs = report::render_svgs(plots);
  std::string body_tables = tables.str();
  for (size_t p = 0; p < svgs.size(); ++p) {
    const std::string key = "%%PLOT" + std::to_string(p) + "%%";
    body_tables.replace(body_tables.find(key), key.size(), svgs[p]);
  }
  std::ostringstream body;
  body << "<h1>Hummel series over packing seeds</h1><p>" << seeds.size()
       << " packs, each filled from its own seed (rocks and placement), loaded at " << s.plate_speed_m_s << " m/s";
  if (speed_check)
    body << "; " << report::html_escape(speed_check->label) << " reruns the same pack at " << speed_check->plate_speed_m_s
         << " m/s to check that loading is quasi-static";
  body << ". Displacement is measured from the seating load (" << 100.0 * cmp.seating_fraction
       << " % of the peak), so that the free travel above packs of different heights is not counted as scatter; "
          "forces are compared on the loading branch at "
       << cmp.points << " displacements. Every run has its own report:";
  for (const auto& r : seeds) body << " <a href=\"" << report::html_escape(r.dir) << "/report.html\">" << report::html_escape(r.label) << "</a>";
  if (speed_check)
    body << " <a href=\"" << report::html_escape(speed_check->dir) << "/report.html\">" << report::html_escape(speed_check->label) << "</a>";
  body << ".</p>" << body_tables;
  const std::string page = report::html_page("Hummel series", body.str());
  io::write_file_atomically(dir + "/report.html", [&](std::ostream& os) { os << page; });
  nlohmann::json out = {{"tool", "ballast hummel"}, {"tool_version", BALLAST_VERSION}, {"settings", sim::to_json(s)}};
  for (const char* k : {"comparison", "runs", "peaks"}) out[k] = comparison.at(k);
  io::write_file_atomically(dir + "/summary.json", [&](std::ostream& os) { os << out.dump(2) << '\n'; });
  return out;
}

}  // namespace ballast::output
