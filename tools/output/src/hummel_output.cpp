#include "ballast/output/hummel_output.h"

#include <filesystem>
#include <sstream>

#include "ballast/output/curve_files.h"
#include "ballast/output/sample_view.h"
#include "ballast/shape/io/atomic_file.h"
#include "ballast/shape/io/yade_text.h"
#include "ballast/shape/report/html.h"
#include "ballast/shape/report/plot.h"

namespace ballast::output {

namespace fs = std::filesystem;

std::string kn_label(double f) {
  std::ostringstream o;
  o << f / 1000.0;
  return o.str();
}

std::string peak_dir_name(double peak_N) { return "peak_" + kn_label(peak_N) + "kN"; }

void write_hummel_pack(const std::string& dir, const io::ShapeSet& pack) {
  fs::create_directories(dir);
  io::write_shape_set(pack, dir + "/pack.shapes.json");
  std::vector<io::YadeBody> yb;
  for (size_t i = 0; i < pack.shapes.size(); ++i) yb.push_back({static_cast<int>(i), pack.shapes[i].shape});
  io::write_yade_text(yb, dir + "/pack.txt");
}

HummelRecorder::HummelRecorder(std::string dir, std::vector<double> peaks_N, bool vtk)
    : dir_(std::move(dir)), peaks_(std::move(peaks_N)) {
  if (vtk) vtk_ = std::make_unique<VtkFrames>(dir_, 0);
  peak_svg.resize(peaks_.size());
}

void HummelRecorder::stage(const sim::Simulation&, const std::string& name) {
  if (name.rfind("load", 0) != 0) return;
  ++loading_;
  if (vtk_ && loading_ < static_cast<int>(peaks_.size())) vtk_->set_dir(dir_ + "/" + peak_dir_name(peaks_[loading_]) + "/vtk");
}

void HummelRecorder::moment(const sim::Simulation& sim, const std::string& what) {
  if (what == "start" && loading_ == 0) before_svg = sample_svg(sim.world(), 320, "sample before loading");
  if (what == "peak" && loading_ >= 0 && loading_ < static_cast<int>(peak_svg.size()))
    peak_svg[loading_] = sample_svg(sim.world(), 320, "sample at peak");
  // The Hummel test's frames: at the start, when the plate reverses, at the end.
  if (vtk_) vtk_->moment(sim, what);
}

nlohmann::json hummel_peak_json(const sim::HummelPeakResult& p) {
  const sim::LoadTestResult& t = p.test;
  namespace k = hummel_keys;
  return {{k::peak_target_N, p.peak_target_N},
          {k::peak_N, t.peak_force_N},
          {k::max_displacement_m, t.max_plate_m},
          {k::permanent_displacement_m, t.final_plate_m},
          {"max_crosshead_displacement_m", t.max_crosshead_m},
          {"permanent_crosshead_displacement_m", t.final_crosshead_m},
          {k::breaks, t.breaks.size()},
          {k::rocks_before, p.rocks_before},
          {k::rocks_after, p.rocks_after},
          {"mass_before_kg", p.mass_before_kg},
          {"mass_after_kg", p.mass_after_kg},
          {"loading_work_J", t.loading_work_J},
          {"unloading_work_J", t.unloading_work_J},
          {"steps", t.steps},
          {"dt_s", t.dt_s},
          {"inertia_scaling", {{"dt_floor_s", t.dt_floor_s},
                               {"bodies", t.inertia_scaled_bodies},
                               {"added_inertia_kg", t.inertia_added_kg},
                               {"largest_scale", t.inertia_scale_max},
                               {"kinetic_energy_removed_J", t.inertia_scaling_J}}},
          {k::wall_s, t.wall_s},
          {"notices", t.notices},
          {"stopped_early", t.stopped}};
}

nlohmann::json write_hummel_outputs(const std::string& dir, const sim::HummelSettings& s, const nlohmann::json& filling,
                                    const sim::HummelResult& result, const HummelRecorder* rec) {
  const nlohmann::json settings = sim::to_json(s);
  nlohmann::json series = nlohmann::json::array();
  for (const sim::HummelPeakResult& p : result.peaks) {
    const std::string sub = dir + "/" + peak_dir_name(p.peak_target_N);
    fs::create_directories(sub);
    write_curve_csv(sub + "/force_displacement.csv", p.test);
    write_psd_csv(sub + "/psd.csv", p.psd_before, p.psd_after);
    write_events_csv(sub + "/events.csv", p.test);
    nlohmann::json r = hummel_peak_json(p);
    const nlohmann::json full = {{"tool", "ballast hummel"},
                                 {"tool_version", BALLAST_VERSION},
                                 {"settings", settings},
                                 {hummel_keys::filling, filling},
                                 {"conventions", {{"displacement", "plate (and crosshead) travel downwards from the plate's start, 1 mm above the highest rock, m"},
                                                  {"force", "on the plate, compression positive, N"}}},
                                 {hummel_keys::result, r}};
    io::write_file_atomically(sub + "/summary.json", [&](std::ostream& os) { os << full.dump(2) << '\n'; });
    r["directory"] = peak_dir_name(p.peak_target_N);
    series.push_back(r);
  }

  // The report over the peaks.
  report::Plot fd;
  fd.title = "Hummel test: force on the plate";
  fd.xlabel = "plate displacement (mm)";
  fd.ylabel = "force (kN)";
  fd.width_px = 640;
  fd.height_px = 380;
  const char* colours[] = {"#1f77b4", "#2ca02c", "#9467bd", "#8c564b", "#e377c2"};
  for (size_t i = 0; i < result.peaks.size(); ++i) {
    const sim::HummelPeakResult& p = result.peaks[i];
    report::Series sr;
    sr.title = "peak " + kn_label(p.peak_target_N) + " kN";
    sr.color = colours[i % 5];
    for (const sim::CurveSample& c : p.test.curve) {
      sr.x.push_back(1e3 * c.plate_m);
      sr.y.push_back(1e-3 * c.force_N);
    }
    fd.series.push_back(sr);
    if (!p.test.breaks.empty()) {
      report::Series b;
      b.title = "breaks (" + kn_label(p.peak_target_N) + " kN)";
      b.style = report::Series::Style::points;
      b.color = "#d62728";
      for (const sim::BreakRecord& br : p.test.breaks) {
        b.x.push_back(1e3 * br.plate_m);
        b.y.push_back(1e-3 * br.force_N);
      }
      fd.series.push_back(b);
    }
  }
  report::Plot psd;
  psd.title = "Particle size distribution";
  psd.xlabel = "sieve aperture (mm)";
  psd.ylabel = "mass passing (%)";
  psd.log_x = true;
  psd.width_px = 640;
  psd.height_px = 380;
  {
    report::Series b;
    b.title = "before loading";
    b.style = report::Series::Style::linespoints;
    b.color = "#7f7f7f";
    b.x = result.peaks.front().psd_before.sieve_mm;
    b.y = result.peaks.front().psd_before.passing_percent;
    psd.series.push_back(b);
    for (size_t i = 0; i < result.peaks.size(); ++i) {
      report::Series a;
      a.title = "after " + kn_label(result.peaks[i].peak_target_N) + " kN";
      a.style = report::Series::Style::linespoints;
      a.color = colours[i % 5];
      a.x = result.peaks[i].psd_after.sieve_mm;
      a.y = result.peaks[i].psd_after.passing_percent;
      psd.series.push_back(a);
    }
  }
  const auto svgs = report::render_svgs({fd, psd});
  std::ostringstream body;
  body << "<h1>Hummel test</h1><p>Decagonal tube of facets, sample trimmed at " << 1e3 * s.sample_height_m << " mm, plate at "
       << s.plate_speed_m_s << " m/s, crushing "
       << (s.mechanisms.crushing ? "on (" + s.mechanisms.crush_criterion + " criterion)" : std::string("off"))
       << ", normal law " << s.mechanisms.normal_law
       << (s.frame_stiffness_N_m > 0.0 ? ", frame stiffness " + std::to_string(s.frame_stiffness_N_m) + " N/m" : std::string(""))
       << ". Filling: " << filling.value("rocks_in_sample", 0) << " rocks in " << filling.value("rounds", 0)
       << " rounds, porosity " << filling.value("porosity_below_sample_height", 0.0) << ".</p>";
  std::vector<std::vector<std::string>> table;
  for (const auto& r : series) {
    auto num = [](double v, int p) {
      std::ostringstream o;
      o.precision(p);
      o << v;
      return o.str();
    };
    namespace k = hummel_keys;
    table.push_back({num(1e-3 * r[k::peak_target_N].get<double>(), 4), num(1e-3 * r[k::peak_N].get<double>(), 4),
                     num(1e3 * r[k::max_displacement_m].get<double>(), 4), num(1e3 * r[k::permanent_displacement_m].get<double>(), 4),
                     std::to_string(r[k::breaks].get<int>()), num(r["loading_work_J"].get<double>(), 4),
                     num(r[k::wall_s].get<double>(), 3),
                     "<a href=\"" + r["directory"].get<std::string>() + "/summary.json\">" + r["directory"].get<std::string>() + "</a>"});
  }
  body << report::html_table({"peak target (kN)", "peak reached (kN)", "max displacement (mm)", "permanent (mm)", "breaks",
                              "loading work (J)", "wall (s)", "outputs"},
                             table, false);
  body << "<h2>Force and displacement</h2>" << svgs[0] << "<h2>Particle size distribution</h2>" << svgs[1];
  if (rec) {
    body << "<h2>The sample</h2><div style=\"display:flex;gap:2em;flex-wrap:wrap\"><figure>" << rec->before_svg
         << "<figcaption>before loading (side view)</figcaption></figure>";
    if (!rec->peak_svg.empty() && !rec->peak_svg.back().empty())
      body << "<figure>" << rec->peak_svg.back() << "<figcaption>at the peak of " << kn_label(result.peaks.back().peak_target_N)
           << " kN</figcaption></figure>";
    body << "</div>";
  }
  body << "<h2>Settings</h2><pre>" << report::html_escape(settings.dump(2)) << "</pre>";
  const std::string page = report::html_page("Hummel test", body.str());
  io::write_file_atomically(dir + "/report.html", [&](std::ostream& os) { os << page; });
  nlohmann::json out = {{"tool", "ballast hummel"}, {"tool_version", BALLAST_VERSION}, {"settings", settings},
                        {hummel_keys::filling, filling}, {hummel_keys::series, series}};
  io::write_file_atomically(dir + "/summary.json", [&](std::ostream& os) { os << out.dump(2) << '\n'; });
  return out;
}

}  // namespace ballast::output
