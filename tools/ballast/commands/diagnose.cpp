// `ballast diagnose RECORDING... --config calib.toml --out DIR [--from CALIB_DIR]`: locate where the
// calibrated model misses the recordings, screen the catalogue of left-out mechanisms, refit the
// promising ones and name the answer (sim/include/ballast/sim/calibrate/diagnosis.h; docs/diagnose.md).
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <deque>
#include <filesystem>
#include <map>
#include <memory>
#include <sstream>
#include <thread>

#include "../commands.h"
#include "ballast/shape/io/output_set.h"
#include "ballast/campaign/journal.h"
#include "ballast/campaign/packs.h"
#include "ballast/campaign/runners.h"
#include "ballast/output/calibration_output.h"
#include "ballast/shape/io/atomic_file.h"
#include "ballast/shape/report/html.h"
#include "ballast/shape/report/plot.h"
#include "ballast/sim/calibrate/diagnosis.h"

namespace fs = std::filesystem;

namespace ballast::cli {
namespace {

std::string num(double v, int digits = 3) { return report::number_cell(v, digits); }

// Per peak load: the recordings tested to it over the seed bands (mean ± 2 sd between packs) of the
// baseline's and the answer's best fits, travel from the seating point.
std::vector<std::string> band_plots(const sim::Diagnosis& d, const sim::CalibrationProblem& p) {
  std::vector<report::Plot> plots;
  const char* colors[] = {"#1f77b4", "#d62728"};
  for (double peak : p.peaks_N()) {
    report::Plot pl;
    pl.title = "to " + num(peak / 1e3) + " kN: recordings (black) over the seed bands (mean, mean +/- 2 sd between packs)";
    pl.xlabel = "crosshead travel from seating (mm)";
    pl.ylabel = "force (kN)";
    pl.width_px = 640, pl.height_px = 400;
    for (const auto& rec : p.recordings) {
      if (rec.peak_force_N != peak) continue;
      report::Series rs;
      rs.title = plots.empty() && pl.series.empty() ? "recording" : "";
      rs.color = "#000000";
      rs.line_width = 1.0;
      // From the seating point, as the bands and the features (read_calibration checked it exists).
      const std::vector<sim::CurvePoint> c = sim::curve_points(rec.recording);
      const double seat = sim::loading_reach(c, rec.spec.seating_fraction * rec.peak_force_N);
      const size_t every = std::max<size_t>(1, c.size() / 800);
      for (size_t i = 0; i < c.size(); i += every) rs.x.push_back(1e3 * (c[i].travel_m - seat)), rs.y.push_back(1e-3 * c[i].force_N);
      pl.series.push_back(std::move(rs));
    }
    int m = 0;
    for (const auto& b : d.bands) {
      if (b.peak_N != peak) continue;
      for (int k = -1; k <= 1; ++k) {
        report::Series sr;
        sr.title = k == 0 ? b.model + " (" + std::to_string(b.packs) + " packs)" : "";
        sr.color = colors[m % 2];
        sr.line_width = k == 0 ? 2.0 : 0.8;
        auto add = [&](const std::vector<double>& f, const std::vector<double>& mean, const std::vector<double>& sd) {
          for (size_t i = 0; i < f.size(); ++i)
            if (std::isfinite(mean[i]) && std::isfinite(sd[i])) sr.x.push_back(1e3 * (mean[i] + 2.0 * k * sd[i])), sr.y.push_back(1e-3 * f[i]);
        };
        add(b.load_force_N, b.load_mean_m, b.load_sd_m);
        add(b.unload_force_N, b.unload_mean_m, b.unload_sd_m);
        if (!sr.x.empty()) pl.series.push_back(std::move(sr));
      }
      ++m;
    }
    plots.push_back(std::move(pl));
  }
  return report::render_svgs(plots);
}

void write_report(const std::string& dir, const nlohmann::json& j, const std::vector<std::string>& band_svgs) {
  std::ostringstream body;
  body << "<h1>Diagnosis</h1>\n<p><b>Verdict: " << report::html_escape(j["verdict"].get<std::string>());
  if (!j["mechanism"].is_null()) body << " &mdash; " << report::html_escape(j["mechanism"].get<std::string>());
  body << "</b>. Misfit (&chi;&sup2;/dof) at the baseline's best fit " << num(j["misfit_before"].get<double>())
       << ", after " << num(j["misfit_after"].get<double>()) << ".</p>\n<p>" << report::html_escape(j["rule"].get<std::string>())
       << "</p>\n";
  for (const auto& n : j["notes"]) body << "<p class=\"warn\">" << report::html_escape(n.get<std::string>()) << "</p>\n";
  body << "<h2>The recordings against the baseline" << (j["mechanism"].is_null() ? "" : " and the answer") << "</h2>\n<p>"
       << report::html_escape(j["bands_note"].get<std::string>()) << ".</p>\n";
  for (const auto& svg : band_svgs) body << svg << "\n";
  std::vector<std::vector<std::string>> rows;
  if (j["located"].contains("phases"))
    for (const auto& p : j["located"]["phases"])
      rows.push_back({report::html_escape(p["phase"].get<std::string>()), num(p["chi2"].get<double>()), std::to_string(p["dof"].get<int>()),
                      num(p["p_value"].get<double>(), 2), p["significant"].get<bool>() ? "<b>yes</b>" : "no"});
  body << "<h2>Where the baseline misses (by phase)</h2>\n" << report::html_table({"phase", "chi2", "dof", "p", "significant"}, rows);
  rows.clear();
  for (const auto& s : j["screening"])
    rows.push_back({report::html_escape(s["candidate"].get<std::string>()), report::html_escape(s.value("physics", "")),
                    report::html_escape(s.value("parameter", "")),
                    s["ok"].get<bool>() ? num(s["screened_at"].get<double>()) + (s.contains("failed_settings") ? " (weaker: stronger ones failed)" : "")
                                        : "failed at every setting tried",
                    s["ok"].get<bool>() ? num(s["chi2_drop_linear"].get<double>()) : "failed",
                    num(s["step"].get<double>()), s["ok"].get<bool>() ? num(s["chi2_drop_fixed_base"].get<double>()) : "-",
                    s["ok"].get<bool>() ? num(s["effect_chi2"].get<double>()) : "-",
                    s["ok"].get<bool>() ? num(s["distinct_chi2"].get<double>()) : "-",
                    s["ok"].get<bool>() ? num(s["distinct_chaos_chi2"].get<double>()) : "-"});
  body << "<h2>Screening at the baseline's best fit</h2>\n<p>The score is the linear drop of &chi;&sup2; a step along the "
          "candidate's effect gives with the base parameters free to move as well (their effect measured by one step "
          "each); the column after the step holds them at the baseline's values. A setting whose runs fail (a baseline at "
          "the edge of pulverising fails at a strong push) is moved halfway to the mechanism's null and run again, twice at "
          "most. The last three columns say how visible each candidate is in these recordings: how far its setting moves the "
          "curve, in &chi;&sup2;; the part of that the base parameters cannot make; and the share of that part the runs' own "
          "chaos gives (another rock breaks first), from the spread of the effect between the packing seeds. Where the part "
          "less its chaos is under the screening threshold, a mechanism of that strength would be hidden by the base "
          "parameters: a verdict of none cannot rule it out.</p>\n";
  if (j.contains("lab_speed"))
    body << "<p>Rate-dependent candidates run on the laboratory's clock: the press at "
         << num(6e4 * j["lab_speed"]["lab_speed_m_s"].get<double>()) << " mm/min ("
         << report::html_escape(j["lab_speed"]["from"].get<std::string>()) << ").</p>\n";
  body << report::html_table({"candidate", "physics", "parameter", "screened at", "chi2 drop (linear)", "step", "with base held",
                              "its effect (chi2)", "beyond the base (chi2)", "of which chaos (chi2)"},
                             rows, 3);
  rows.clear();
  if (j.contains("refits"))
    for (const auto& r : j["refits"]) {
      std::string pars;
      for (const auto& p : r["parameters"]) pars += p["key"].get<std::string>() + " " + num(p["best"].get<double>()) + " [" + num(p["lo95"].get<double>()) + ", " + num(p["hi95"].get<double>()) + "]; ";
      const std::string name = r["candidate"].get<std::string>();
      rows.push_back({"<a href=\"refit_" + report::html_escape(name) + "/report.html\">" + report::html_escape(name) + "</a>",
                      num(r["misfit"]["total"]["chi2_per_dof"].get<double>()), num(r["chi2_drop"].get<double>()), report::html_escape(pars)});
    }
  body << "<h2>Refits</h2>\n" << report::html_table({"candidate", "chi2/dof", "chi2 drop", "parameters (best [95 %])"}, rows, 1, 3);
  rows.clear();
  for (const char* model : {"baseline", "answer"}) {
    if (!j["held_out"].contains(model)) continue;
    const auto& h = j["held_out"][model];
    for (const auto& c : h["parts"]) {
      std::string pars;
      if (c.contains("parameters"))
        for (const auto& p : c["parameters"]) pars += p["key"].get<std::string>() + " " + num(p["best"].get<double>()) + " [" + num(p["lo95"].get<double>()) + ", " + num(p["hi95"].get<double>()) + "]; ";
      const bool ok = c["ok"].get<bool>();
      rows.push_back({report::html_escape(h["model"].get<std::string>()), report::html_escape(c["part"].get<std::string>()),
                      ok ? num(c["chi2_fit"].get<double>()) + " / " + std::to_string(c["features_fit"].get<int>()) : "failed",
                      ok ? num(c["chi2_held_out"].get<double>()) + " / " + std::to_string(c["features_held_out"].get<int>()) : "-",
                      report::html_escape(ok ? pars : c.value("error", ""))});
    }
  }
  body << "<h2>Held out: each peak load and each branch calibrated alone</h2>\n<p>"
       << report::html_escape(j["held_out"]["note"].get<std::string>()) << ". A model that predicts the held-out part better is "
       << "the better model; base parameters that disagree between parts point at missing physics.</p>\n"
       << report::html_table({"model", "calibrated on", "chi2 / features (own part)", "chi2 / features (held out)", "parameters (best [95 %])"}, rows, 2, 4);
  body << "<p>Baseline calibration: <a href=\"baseline/report.html\">baseline/report.html</a>; every number: "
          "<a href=\"diagnosis.json\">diagnosis.json</a>.</p>\n";
  const std::string page = report::html_page("Diagnosis", body.str());
  io::write_file_atomically(dir + "/report.html", [&](std::ostream& o) { o << page; });
}

int run(Args& args) {
  const auto config = args.value("config");
  const auto out = args.value("out");
  const auto from = args.value("from");
  const long threads_opt = args.integer("threads", 0);
  const long refits = args.integer("refits", 2);
  const auto only = args.value("candidates");
  const bool full_refits = args.flag("full-refits");
  const bool every_refit = args.flag("every-refit");
  args.finish();
  if (!config) throw CliError("--config calib.toml is required (docs/calibrate.md)");
  if (!out) throw CliError("--out DIR is required");
  if (threads_opt < 0 || threads_opt > 4096) throw CliError("--threads: expected 0 (every core) to 4096");
  if (refits < 0 || refits > 20) throw CliError("--refits: expected 0 to 20 candidates");
  io::check_output_dir(*out);
  if (from && !fs::is_regular_file(*from + "/journal.jsonl"))
    throw CliError("--from " + *from + ": no journal.jsonl there (expected the --out folder of a calibrate run)");
  std::vector<sim::Candidate> candidates = sim::hummel_candidates();
  if (only) {
    std::vector<sim::Candidate> chosen;
    std::string names;
    for (const auto& c : candidates) names += (names.empty() ? "" : ", ") + c.name;
    std::stringstream list(*only);
    for (std::string name; std::getline(list, name, ',');) {
      const auto it = std::find_if(candidates.begin(), candidates.end(), [&](const sim::Candidate& c) { return c.name == name; });
      if (it == candidates.end()) throw CliError("--candidates: unknown candidate '" + name + "', expected a comma-separated list of " + names);
      if (std::none_of(chosen.begin(), chosen.end(), [&](const sim::Candidate& c) { return c.name == name; })) chosen.push_back(*it);
    }
    if (chosen.empty()) throw CliError("--candidates: expected at least one of " + names);
    candidates = chosen;
  }
  campaign::MpiSession mpi(nullptr, nullptr);
  const sim::CalibrationProblem base = sim::read_calibration(*config, args.positionals());
  const std::string dir = *out;
  if (!(mpi.active() && mpi.rank() > 0)) fs::create_directories(dir + "/baseline");
  if (from && !(mpi.active() && mpi.rank() > 0)) {
    // The calibration's runs are the baseline's: its journal is replayed, not rerun.
    const std::string target = dir + "/baseline/journal.jsonl";
    if (!fs::exists(target)) fs::copy_file(*from + "/journal.jsonl", target);
  }
  const int cores = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  const int threads = threads_opt > 0 ? static_cast<int>(threads_opt) : base.threads > 0 ? base.threads : mpi.active() ? 1 : cores;
  campaign::PackStore packs(base, base.pack_cache.empty() ? dir + "/packs" : base.pack_cache);
  // One task function for every stage: a task names its model (empty: the base problem, else the
  // candidate switched on), so that MPI ranks, which serve every stage, run it with the right physics
  // on the baseline's packs (common random numbers).
  std::map<std::string, sim::CalibrationProblem> models = {{"", base}};
  for (const auto& c : candidates) models.emplace(c.name, sim::with_candidate(base, c));
  const campaign::TaskFunction task = [&models, &packs](const sim::EvaluationTask& t) {
    const auto it = models.find(t.model);
    if (it == models.end()) {
      sim::EvaluationResult r;
      r.error = "unknown model '" + t.model + "'";
      return r;
    }
    return sim::evaluate(it->second, packs.get(t.seed), t);
  };
  if (mpi.active() && mpi.rank() > 0) {
    mpi.serve(task);
    return 0;
  }
  const sim::TaskRunner inner = mpi.active() ? mpi.runner(threads, task) : campaign::local_runner(threads, task);
  std::deque<std::unique_ptr<campaign::Journal>> journals;
  // The runs each stage made (a journal's replays are not runs): diagnosis.json's timing.
  auto runs_by_stage = std::make_shared<std::map<std::string, size_t>>();
  const sim::RunnerFactory factory = [&](const std::string& label, const sim::CalibrationProblem& p) -> sim::TaskRunner {
    // The model of problem p: the candidate whose parameter it frees beyond the base's.
    std::string model;
    if (p.parameters.size() > base.parameters.size())
      for (const auto& c : candidates)
        if (c.parameter.key == p.parameters.back().key) model = c.name;
    fs::create_directories(dir + "/" + label);
    const std::string path = dir + "/" + label + "/journal.jsonl";
    journals.push_back(std::make_unique<campaign::Journal>(path, p.fingerprint(), fs::exists(path)));
    const sim::TaskRunner tagged = [inner, model, runs_by_stage, label](const std::vector<sim::EvaluationTask>& tasks,
                                                                         std::vector<sim::EvaluationResult>& results,
                                                                         const std::function<void(size_t)>& done) {
      (*runs_by_stage)[label] += tasks.size();
      std::vector<sim::EvaluationTask> t = tasks;
      for (auto& x : t) x.model = model;
      inner(t, results, done);
    };
    return campaign::journaled(*journals.back(), tagged);
  };
  std::printf("diagnose: laboratory crosshead speed %.4g mm/min, the clock of rate-dependent candidates (%s)\n",
              6e4 * base.settings.lab_speed(), base.config_echo["lab_speed"].value("from", "the default").c_str());
  sim::DiagnosisSettings ds;
  ds.refits = static_cast<int>(refits);
  ds.refit_from_baseline = !full_refits;
  ds.stop_when_fitted = !every_refit;
  const auto t0 = std::chrono::steady_clock::now();
  const sim::Diagnosis d = sim::diagnose(base, candidates, ds, factory, [&](const std::string& m) {
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::printf("diagnose: %s (%.0f s)\n", m.c_str(), s);
    std::fflush(stdout);
  });
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  mpi.stop();
  size_t runs = 0;
  for (const auto& [stage, n] : *runs_by_stage) runs += n;
  const nlohmann::json timing = {{"wall_s", wall}, {"threads_rank0", threads}, {"mpi_ranks", mpi.size()}, {"runs", runs},
                                 {"runs_by_stage", *runs_by_stage},
                                 {"runs_note", "simulations run by this invocation, per stage folder (a journal's replays are not counted)"}};
  output::write_calibration_outputs(dir + "/baseline", base, d.baseline, BALLAST_VERSION, timing);
  for (const auto& [c, r] : d.refits)
    output::write_calibration_outputs(dir + "/refit_" + c.name, sim::with_candidate(base, c), r, BALLAST_VERSION, timing);
  nlohmann::json j = sim::to_json(d, base);
  j[sim::diagnosis_keys::report] = "report.html";
  j["tool"] = std::string("ballast diagnose ") + BALLAST_VERSION;
  j["timing"] = timing;
  // The clock of rate-dependent candidates (the laboratory's crosshead speed, docs/calibrate.md).
  if (base.config_echo.contains("lab_speed")) j["lab_speed"] = base.config_echo["lab_speed"];
  write_report(dir, j, band_plots(d, base));
  io::write_file_atomically(dir + "/diagnosis.json", [&](std::ostream& o) { o << j.dump(2) << "\n"; });
  for (const auto& s : d.screening)
    std::printf("screen %-20s chi2 drop %s (base held: %s; its effect %s, beyond the base %s, of which chaos %s)%s\n",
                s.candidate.name.c_str(), s.ok ? num(s.chi2_drop).c_str() : "-", s.ok ? num(s.chi2_drop_fixed_base).c_str() : "-",
                s.ok ? num(s.effect_chi2).c_str() : "-", s.ok ? num(s.distinct_chi2).c_str() : "-",
                s.ok ? num(s.distinct_chaos_chi2).c_str() : "-",
                s.ok ? (s.failed_settings.empty() ? "" : (" at " + num(s.screened_at) + ", the stronger settings' runs failed").c_str())
                     : (" (failed at every setting tried: " + s.error + ")").c_str());
  for (const char* model : {"baseline", "answer"})
    if (j["held_out"].contains(model)) {
      const auto& h = j["held_out"][model];
      std::printf("held out (%s): peaks chi2 %s over %d features, branches chi2 %s over %d features\n", h["model"].get<std::string>().c_str(),
                  num(h["chi2_held_out_peaks"].get<double>()).c_str(), h["features_held_out_peaks"].get<int>(),
                  num(h["chi2_held_out_branches"].get<double>()).c_str(), h["features_held_out_branches"].get<int>());
    }
  std::printf("verdict: %s%s; misfit chi2/dof %.3g before, %.3g after\n", d.verdict.c_str(),
              d.mechanism.empty() ? "" : (" (" + d.mechanism + ")").c_str(), d.misfit_before, d.misfit_after);
  std::printf("wrote %s/diagnosis.json, report.html, baseline/ (%.0f s, %zu runs)\n", dir.c_str(), wall, runs);
  return 0;
}

}  // namespace

const Command kDiagnose{
    "diagnose", "locate where the calibrated model misses, name the left-out mechanism, refit and show the fit improve",
    "usage: ballast diagnose RECORDING... --config calib.toml --out DIR [--from CALIB_DIR] [--refits N]\n"
    "                        [--candidates NAME,...] [--full-refits] [--every-refit] [--threads N]\n"
    "       mpirun -np N ballast diagnose ... (rank 0 runs the diagnosis, the other ranks its runs)\n"
    "\n"
    "Calibrates the base model (or replays the runs of --from, a calibrate --out folder), splits its misfit\n"
    "by phase and feature against the noise, screens each candidate mechanism (frame compliance, wall\n"
    "friction, Weibull strength scatter, a strength size effect, contact plasticity, rolling resistance,\n"
    "rate dependence) at the baseline's best fit on the same packs, refits the --refits most promising (2)\n"
    "with their parameter free, and gives the verdict: the mechanism with its interval, 'none' (the base\n"
    "model fits) or 'unexplained' (a significant misfit that no candidate removes). A refit continues the\n"
    "baseline: its runs (the mechanism off) and its scatter between packs are reused and a smaller design\n"
    "covers the baseline's trusted box; --full-refits calibrates each candidate from scratch (about twice\n"
    "the runs). The refits stop once one names its mechanism and fits within the noise; --every-refit\n"
    "refits every candidate chosen (up to --refits). --candidates screens only those named.\n"
    "docs/diagnose.md.\n"
    "Writes DIR/diagnosis.json, DIR/report.html, DIR/baseline/ and DIR/refit_<candidate>/ (calibrate's files);\n"
    "each stage's runs are journalled in its folder, so a rerun into DIR continues where it stopped.\n",
    run,
    {}};

}  // namespace ballast::cli
