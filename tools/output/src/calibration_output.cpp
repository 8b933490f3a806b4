#include "ballast/output/calibration_output.h"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <sstream>

#include "ballast/output/hummel_output.h"
#include "ballast/shape/io/atomic_file.h"
#include "ballast/shape/report/html.h"
#include "ballast/shape/report/plot.h"

namespace fs = std::filesystem;

namespace ballast::output {
namespace {

std::string num(double v, int digits = 4) { return report::number_cell(v, digits); }

const char* kColors[] = {"#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e", "#8c564b", "#17becf", "#7f7f7f"};

// The seed-mean features' residuals over their noise: (recording - best fit) / sigma per feature.
std::vector<double> standardised_residuals(const sim::CampaignResult& r) {
  std::vector<double> z;
  const auto& bp = r.points[r.best_point];
  for (size_t f = 0; f < r.recording_features.size(); ++f) {
    const double sd = std::sqrt(std::pow(r.scatter_sd[f], 2) + std::pow(r.sensor_sd[f], 2));
    z.push_back(bp.ok && sd > 0 ? (r.recording_features[f] - bp.mean_features[f]) / sd : std::nan(""));
  }
  return z;
}

}  // namespace

nlohmann::json calibration_json(const sim::CalibrationProblem& p, const sim::CampaignResult& r, const std::string& version) {
  nlohmann::json j;
  j["tool"] = "ballast calibrate " + version;
  j["scenario"] = p.scenario;
  j["units"] = "SI: m, N, s, Pa; angles in degrees; travel features in m from the seating point, PSD in % passing";
  j["sign_convention"] = "compression positive: force on the plate and travel downwards";
  for (const auto& e : r.parameters) {
    nlohmann::json pe = {{"key", e.key},       {"best", e.best},   {"median", e.median}, {"lo95", e.lo95},
                         {"hi95", e.hi95},     {"interval_fraction_of_range", e.interval_fraction},
                         {"determined", e.determined}};
    if (!e.determined) pe["note"] = "undetermined: the data leave its 95 % interval over more than 80 % of the range";
    j["parameters"].push_back(pe);
    namespace k = calibration_keys;
    j[k::best][e.key] = {{k::value, e.best}, {k::lo95, e.lo95}, {k::hi95, e.hi95}, {k::determined, e.determined}};
  }
  j["correlation"] = r.correlation;
  j["misfit"] = r.misfit;
  if (r.misfit.contains("total")) j[calibration_keys::chi2_per_dof] = r.misfit["total"]["chi2_per_dof"];
  const auto features = p.features();
  const auto& bp = r.points[r.best_point];
  for (size_t f = 0; f < features.size(); ++f)
    j["noise"]["features"].push_back({{"name", features[f].name},
                                      {"phase", features[f].phase},
                                      {"recording", r.recording_features[f]},
                                      {"best_fit_mean", bp.ok ? bp.mean_features[f] : std::nan("")},
                                      {"scatter_sd", r.scatter_sd[f]},
                                      {"sensor_sd", r.sensor_sd[f]},
                                      {"surrogate_sd", r.surrogate_sd[f]}});
  j["noise"]["scatter_packs"] = r.scatter_packs;
  j["noise"]["correlation_shrinkage"] = r.shrinkage;
  for (const auto& t : r.tails) {
    nlohmann::json names = nlohmann::json::array();
    for (size_t k : t.recordings) names.push_back("r" + std::to_string(k + 1));
    j["noise"]["tails"].push_back({{"recordings", names}, {"nu", std::isinf(t.nu) ? nlohmann::json("inf") : nlohmann::json(t.nu)},
                                   {"loo_gain", t.loo_gain}});
  }
  j["noise"]["tails_note"] =
      "per group of recordings whose features are the same runs': the degrees of freedom of a multivariate t fitted to the "
      "packs at the scatter point, chosen by leave-one-out prediction, and its gain in log-likelihood of the left-out packs "
      "over the best Gaussian's (Gaussian packs give a few units); reported, not used by the misfit (Gaussian with C)";
  j["noise"]["model"] =
      "Sigma = C per recording (its pack is another pack) + C / n_seeds (the seed mean's own error, shared by all "
      "recordings) + sensor noise + the response surface's leave-one-out error (posterior only); C = covariance "
      "between packs measured at the scatter point on seeds and scatter_seeds, correlations shrunk towards zero "
      "(optimal intensity, Schaefer-Strimmer, with the jackknife's variance of each correlation; pairs within a recording)";
  j["posterior"] = r.posterior;
  j["posterior"].erase("draws");
  j["notices"] = r.notices;
  j["seeds"] = p.seeds;
  j["scatter_seeds"] = p.scatter_seeds;
  size_t runs = 0, taken = 0;  // run here, and taken over from a prior campaign (a diagnosis's baseline)
  for (size_t k = 0; k < r.points.size(); ++k) (k < r.taken_over ? taken : runs) += r.points[k].runs.size();
  j["runs"] = runs;
  j["points"] = r.points.size();
  if (r.taken_over > 0) {
    j["points_taken_over"] = r.taken_over;
    j["runs_taken_over"] = taken;
  }
  j["search"] =
      "batch-synchronous: maximin Latin hypercube, scatter packs at the best point, Latin hypercube over the "
      "posterior's box, draws from the posterior, the mode; quadratic response surface per feature, posterior by "
      "quasi-Monte Carlo importance sampling (uniform prior on the parameters' scales), mode by NLopt BOBYQA";
  j["config"] = p.config_echo;
  sim::HummelSettings s = p.settings;
  j["settings"] = sim::to_json(s);
  j["fingerprint"] = p.fingerprint();
  return j;
}

void write_calibration_outputs(const std::string& dir, const sim::CalibrationProblem& p, const sim::CampaignResult& r,
                               const std::string& version, const nlohmann::json& timing) {
  fs::create_directories(dir + "/best");
  const auto features = p.features();
  const size_t np = p.parameters.size();

  // evaluations.csv
  io::write_file_atomically(dir + "/evaluations.csv", [&](std::ostream& o) {
    o << "# every run of the campaign; chi2 is the point's (seed mean's) misfit against the recordings with the final noise\n";
    o << "stage,point,seed";
    for (const auto& q : p.parameters) o << "," << q.key;
    o << ",ok,point_chi2,breaks,steps,wall_s,error\n";
    o.precision(10);
    for (size_t k = 0; k < r.points.size(); ++k) {
      const auto& pt = r.points[k];
      for (size_t s = 0; s < pt.runs.size(); ++s) {
        o << pt.stage << "," << k << "," << pt.seeds[s];
        for (double v : pt.values) o << "," << v;
        std::string err = pt.runs[s].error;
        for (char& c : err)
          if (c == ',' || c == '\n' || c == '"') c = ' ';
        o << "," << (pt.runs[s].ok ? 1 : 0) << "," << pt.chi2 << "," << pt.runs[s].breaks << "," << pt.runs[s].steps << ","
          << pt.runs[s].wall_s << "," << err << "\n";
      }
    }
  });

  // best/: curves of the best fit and the recordings as read.
  const auto& bp = r.points[r.best_point];
  for (size_t s = 0; s < bp.runs.size(); ++s)
    for (const auto& c : bp.runs[s].curves)
      io::write_file_atomically(dir + "/best/" + peak_dir_name(c.peak_target_N) + "_seed_" + std::to_string(bp.seeds[s]) + ".csv",
                                [&](std::ostream& o) {
                                  o << "# best fit, crosshead travel from the plate's start (mm), force on the plate (kN)\n";
                                  o << "travel_mm,force_kN,phase\n";
                                  o.precision(8);
                                  for (size_t i = 0; i < c.travel_m.size(); ++i)
                                    o << 1e3 * c.travel_m[i] << "," << 1e-3 * c.force_N[i] << ","
                                      << (c.unloading[i] ? "unload" : "load") << "\n";
                                });

  // report.html
  std::vector<report::Plot> plots;
  for (size_t k = 0; k < p.recordings.size(); ++k) {
    const auto& rec = p.recordings[k];
    report::Plot pl;
    pl.title = "recording " + std::to_string(k + 1) + " (" + fs::path(rec.recording.path).filename().string() + ") against the best fit";
    pl.xlabel = "travel from seating (mm)";
    pl.ylabel = "force (kN)";
    // Travel from the seating point, so that recording and runs share their origin.
    const auto seat_of = [&](const std::vector<double>& d, const std::vector<double>& f, const std::vector<bool>& u) {
      const double F = rec.spec.seating_fraction * rec.peak_force_N;
      for (size_t i = 0; i < d.size(); ++i) {
        if (u[i]) break;
        if (f[i] >= F) return d[i];
      }
      return d.empty() ? 0.0 : d.front();
    };
    for (size_t s = 0; s < bp.runs.size() && s < p.seeds.size(); ++s)
      for (const auto& c : bp.runs[s].curves) {
        if (c.peak_target_N != rec.peak_force_N) continue;
        report::Series sr;
        sr.title = "best fit, seed " + std::to_string(bp.seeds[s]);
        sr.color = kColors[(s + 1) % 8];
        sr.line_width = 1.0;
        const double seat = seat_of(c.travel_m, c.force_N, c.unloading);
        for (size_t i = 0; i < c.travel_m.size(); ++i) sr.x.push_back(1e3 * (c.travel_m[i] - seat)), sr.y.push_back(1e-3 * c.force_N[i]);
        pl.series.push_back(std::move(sr));
      }
    report::Series rs;
    rs.title = "recording";
    rs.color = "#000000";
    rs.line_width = 2.0;
    std::vector<double> d, f;
    std::vector<bool> u;
    for (const auto& smp : rec.recording.samples) d.push_back(smp.displacement_m), f.push_back(smp.force_N), u.push_back(smp.unloading);
    const double seat = seat_of(d, f, u);
    const size_t every = std::max<size_t>(1, d.size() / 1500);
    for (size_t i = 0; i < d.size(); i += every) rs.x.push_back(1e3 * (d[i] - seat)), rs.y.push_back(1e-3 * f[i]);
    pl.series.push_back(std::move(rs));
    plots.push_back(std::move(pl));
  }
  {
    report::Plot pl;
    pl.title = "residual per feature: (recording - best fit) / noise sd";
    pl.xlabel = "feature (in calibration.json's order)";
    pl.ylabel = "residual (sd)";
    report::Series sr;
    sr.title = "residual";
    sr.style = report::Series::Style::boxes;
    sr.color = "#1f77b4";
    const auto z = standardised_residuals(r);
    for (size_t f = 0; f < z.size(); ++f)
      if (std::isfinite(z[f])) sr.x.push_back(double(f + 1)), sr.y.push_back(z[f]);
    pl.series.push_back(sr);
    pl.key = "off";
    plots.push_back(pl);
  }
  for (size_t a = 0; a < np; ++a) {
    report::Plot pl;
    pl.title = "trace of " + p.parameters[a].key;
    pl.xlabel = "point (in order of the campaign)";
    pl.ylabel = p.parameters[a].key;
    pl.log_y = p.parameters[a].log_scale;
    report::Series sr;
    sr.title = "points";
    sr.style = report::Series::Style::points;
    for (size_t k = 0; k < r.points.size(); ++k) sr.x.push_back(double(k)), sr.y.push_back(r.points[k].values[a]);
    pl.series.push_back(sr);
    pl.key = "off";
    pl.width_px = 360, pl.height_px = 240;
    plots.push_back(pl);
  }
  for (size_t a = 0; a < np; ++a)
    for (size_t b = a + 1; b < np; ++b) {
      report::Plot pl;
      pl.title = p.parameters[a].key + " vs " + p.parameters[b].key;
      pl.xlabel = p.parameters[a].key;
      pl.ylabel = p.parameters[b].key;
      pl.log_x = p.parameters[a].log_scale;
      pl.log_y = p.parameters[b].log_scale;
      report::Series post;
      post.title = "posterior draws";
      post.style = report::Series::Style::points;
      post.color = "#9ecae1";
      post.point_type = 7;
      for (const auto& d : r.posterior["draws"]) post.x.push_back(d[a].get<double>()), post.y.push_back(d[b].get<double>());
      report::Series pts;
      pts.title = "runs";
      pts.style = report::Series::Style::points;
      pts.color = "#d62728";
      pts.point_type = 1;
      for (const auto& pt : r.points) pts.x.push_back(pt.values[a]), pts.y.push_back(pt.values[b]);
      pl.series = {post, pts};
      pl.x_range = std::make_pair(p.parameters[a].min, p.parameters[a].max);
      pl.y_range = std::make_pair(p.parameters[b].min, p.parameters[b].max);
      pl.width_px = 360, pl.height_px = 300;
      plots.push_back(pl);
    }
  const auto svgs = report::render_svgs(plots);

  std::ostringstream body;
  body << "<h1>Calibration</h1>\n<p>Scenario " << report::html_escape(p.scenario) << ", " << p.recordings.size()
       << " recording(s), " << np << " free parameter(s), packing seeds";
  for (auto s : p.seeds) body << " " << s;
  body << " (common to every run) and " << r.scatter_packs << " packs at the scatter point.";
  if (r.misfit.contains("total"))
    body << " Misfit at the best fit: &chi;&sup2;/dof = " << num(r.misfit["total"]["chi2_per_dof"].get<double>(), 3) << " (p = "
         << num(r.misfit["total"]["p_value"].get<double>(), 2) << ").";
  body << "</p>\n";
  for (const auto& n : r.notices) body << "<p class=\"warn\">" << report::html_escape(n) << "</p>\n";
  std::vector<std::vector<std::string>> rows;
  for (size_t a = 0; a < np; ++a) {
    const auto& e = r.parameters[a];
    rows.push_back({report::html_escape(e.key), num(e.best), num(e.median), num(e.lo95), num(e.hi95),
                    num(p.parameters[a].min) + " .. " + num(p.parameters[a].max),
                    e.determined ? "yes" : "<b>undetermined</b>"});
  }
  body << "<h2>Parameters</h2>\n"
       << report::html_table({"parameter", "best fit", "median", "95 % low", "95 % high", "range", "determined"}, rows, 1, 5);
  rows.clear();
  for (size_t a = 0; a < np; ++a) {
    std::vector<std::string> row{report::html_escape(p.parameters[a].key)};
    for (size_t b = 0; b < np; ++b) row.push_back(num(r.correlation[a][b], 2));
    rows.push_back(row);
  }
  std::vector<std::string> head{"correlation"};
  for (const auto& q : p.parameters) head.push_back(report::html_escape(q.key));
  body << "<h2>Correlations of the posterior</h2>\n" << report::html_table(head, rows);
  rows.clear();
  if (r.misfit.contains("by_phase"))
    for (const auto& [phase, m] : r.misfit["by_phase"].items())
      rows.push_back({report::html_escape(phase), std::to_string(m["features"].get<int>()), num(m["chi2"].get<double>(), 3),
                      num(m["chi2_per_dof"].get<double>(), 3), num(m["p_value"].get<double>(), 2)});
  body << "<h2>Misfit by phase against the noise</h2>\n"
       << report::html_table({"phase", "features", "chi2", "chi2/dof", "p"}, rows);
  size_t k = 0;
  body << "<h2>Recordings and the best fit</h2>\n";
  for (; k < p.recordings.size(); ++k) body << svgs[k] << "\n";
  body << svgs[k++] << "\n";
  rows.clear();
  const auto z = standardised_residuals(r);
  for (size_t f = 0; f < features.size(); ++f)
    rows.push_back({std::to_string(f + 1) + " " + report::html_escape(features[f].name), report::html_escape(features[f].phase),
                    num(features[f].phase == "psd" ? r.recording_features[f] : 1e3 * r.recording_features[f]),
                    bp.ok ? num(features[f].phase == "psd" ? bp.mean_features[f] : 1e3 * bp.mean_features[f]) : "-",
                    num(features[f].phase == "psd" ? r.scatter_sd[f] : 1e3 * r.scatter_sd[f], 3),
                    num(features[f].phase == "psd" ? r.sensor_sd[f] : 1e3 * r.sensor_sd[f], 3), num(z[f], 3)});
  body << "<h2>Features (mm from seating; PSD % passing)</h2>\n"
       << report::html_table({"feature", "phase", "recording", "best fit", "scatter sd", "sensor sd", "residual (sd)"}, rows, 2);
  body << "<h2>Parameter traces</h2>\n";
  for (size_t a = 0; a < np; ++a) body << svgs[k++] << "\n";
  if (np > 1) body << "<h2>Pair plots</h2>\n";
  while (k < svgs.size()) body << svgs[k++] << "\n";
  body << "<p>Every run: <a href=\"evaluations.csv\">evaluations.csv</a>; every number: <a href=\"calibration.json\">calibration.json</a>.</p>\n";
  const std::string page = report::html_page("Calibration", body.str());
  io::write_file_atomically(dir + "/report.html", [&](std::ostream& o) { o << page; });

  nlohmann::json j = calibration_json(p, r, version);
  j["timing"] = timing;
  io::write_file_atomically(dir + "/calibration.json", [&](std::ostream& o) { o << j.dump(2) << "\n"; });
}

}  // namespace ballast::output
