// The diagnosis on a stand-in simulator whose physics is known: two base parameters (a, b) and two
// candidate mechanisms, "press" (its effect mostly what a lower a does, as a press frame in series
// looks like a softer sample, plus a part of its own) and "decoy" (an effect of its own). Recordings are
// made from other packing seeds with one mechanism on at two magnitudes, or none (negative controls):
// the diagnosis must name the concealed one, not the other, and say "none" on the controls at about
// the rate its 5 % threshold allows. The screening with the base parameters refitted must see the
// press where holding them at the baseline (which absorbed most of it) does not.
#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <map>
#include <memory>

#include "ballast/sim/calibrate/diagnosis.h"
#include "ballast/sim/calibrate/statistics.h"

using namespace ballast::sim;

namespace {

constexpr int kFeatures = 6, kRecordings = 2;

// Features of one recording from a (linear, 1..3), b (log, 0.1..10), press m and decoy q (0..2).
std::vector<double> response(double a, double b, double m, double q) {
  const double lb = std::log(b);
  std::vector<double> y = {a, a + 0.5 * lb, 2 * a - 0.3 * lb, 0.5 * a * a + lb, a + 0.1 * lb * lb, 3 - a + 0.8 * lb};
  const double press[kFeatures] = {-0.3 + 0.2, -0.3 - 0.2, -0.6, -0.6, -0.3 + 0.2, 0.3};
  const double decoy[kFeatures] = {0.0, 0.35, 0.0, -0.35, 0.0, 0.35};
  for (int f = 0; f < kFeatures; ++f) y[f] += m * press[f] + q * decoy[f];
  return y;
}

// The recordings' features on one packing seed. `press_scale` per recording: how much of the press
// it sees (1 each by default; a press frame's share grows with the peak load, so a recording to half
// the load sees half).
std::vector<double> simulate(const std::map<std::string, double>& v, std::uint64_t seed, const std::vector<double>& press_scale = {1.0, 1.0}) {
  auto get = [&](const char* k) { return v.count(k) ? v.at(k) : 0.0; };
  stats::SplitMix rng(seed * 7919 + 3);
  auto normal = [&] { return std::sqrt(-2 * std::log(1 - rng.uniform())) * std::cos(2 * M_PI * rng.uniform()); };
  std::vector<double> y;
  for (int r = 0; r < kRecordings; ++r) {
    // "g" (the mimic candidate of one test below) does exactly what a higher a does.
    const auto one = response(get("a") + 0.3 * get("g"), get("b"), get("m") * press_scale[static_cast<size_t>(r)], get("q"));
    const double common = 0.08 * normal();
    for (int f = 0; f < kFeatures; ++f) y.push_back(one[f] + common + 0.05 * normal());
  }
  // "z" (the scrambler of one test below) has no effect on average: it adds noise of its own to each
  // run, as another crushing sequence does, from a stream the other parameters do not touch.
  if (const double z = get("z"); z > 0) {
    stats::SplitMix other(seed * 104729 + 11);
    for (double& x : y) x += z * 0.1 * std::sqrt(-2 * std::log(1 - other.uniform())) * std::cos(2 * M_PI * other.uniform());
  }
  return y;
}

CalibrationProblem problem(const std::map<std::string, double>& truth, std::uint64_t recording_seed,
                           const std::vector<double>& peaks_N = {1e4, 1e4}) {
  CalibrationProblem p;
  p.seeds = {1, 2};
  p.scatter_seeds = {3, 4, 5, 6, 7, 8};
  p.spec.load_levels = {0.1, 0.5, 0.9};
  p.spec.unload_levels = {0.5, 0.05};
  p.parameters = {{"a", 1.0, 3.0, false}, {"b", 0.1, 10.0, true}};
  const auto y = simulate(truth, recording_seed, {peaks_N[0] / 1e4, peaks_N[1] / 1e4});
  for (int r = 0; r < kRecordings; ++r) {
    RecordingInput in;
    in.spec = p.spec;
    in.peak_force_N = peaks_N[static_cast<size_t>(r)];
    in.features.assign(y.begin() + r * kFeatures, y.begin() + (r + 1) * kFeatures);
    in.sensor_cov.assign(kFeatures * kFeatures, 0.0);
    for (int i = 0; i < kFeatures; ++i) in.sensor_cov[i * (kFeatures + 1)] = 1e-4;
    p.recordings.push_back(in);
  }
  return p;
}

std::vector<Candidate> candidates() {
  return {{"press", "a press in series", {}, {"m", 0.0, 2.0, false}, 1.0, 0.0, ""},
          {"decoy", "an effect of its own", {}, {"q", 0.0, 2.0, false}, 1.0, 0.0, ""}};
}

// Every stage's runner: the problem's free parameters by name, the stand-in's features.
RunnerFactory runners() {
  return [](const std::string&, const CalibrationProblem& p) -> TaskRunner {
    const auto params = p.parameters;
    const std::vector<double> scale = {p.recordings[0].peak_force_N / 1e4, p.recordings[1].peak_force_N / 1e4};
    return [params, scale](const std::vector<EvaluationTask>& tasks, std::vector<EvaluationResult>& results,
                    const std::function<void(size_t)>& done) {
      results.resize(tasks.size());
      for (size_t i = 0; i < tasks.size(); ++i) {
        std::map<std::string, double> v;
        for (size_t j = 0; j < params.size(); ++j) v[params[j].key] = tasks[i].values[j];
        results[i].ok = true;
        results[i].features = simulate(v, tasks[i].seed, scale);
        done(i);
      }
    };
  };
}

const ScreenResult& screening_of(const Diagnosis& d, const std::string& name) {
  for (const auto& s : d.screening)
    if (s.candidate.name == name) return s;
  throw std::runtime_error("no screening of " + name);
}

}  // namespace

TEST_CASE("diagnosis names a concealed mechanism at two magnitudes, not the other, and 'none' on controls", "[sim][calibrate][diagnose]") {
  DiagnosisSettings settings;
  std::map<std::string, int> named;  // "truth -> answer"
  int press_seen_refitted = 0, press_seen_held = 0, press_trials = 0;
  struct Case {
    std::string truth;
    double m, q;
  };
  const Case cases[] = {{"none", 0, 0}, {"press", 0.8, 0}, {"press", 1.5, 0}, {"decoy", 0, 0.8}, {"decoy", 0, 1.5}};
  for (const Case& c : cases)
    for (int k = 0; k < (c.truth == "none" ? 20 : 6); ++k) {
      // Other seeds for the controls, twenty of them to see the false-alarm rate.
      const std::uint64_t seed = (c.truth == "none" ? 4001 : 3001) + static_cast<std::uint64_t>(k);
      const CalibrationProblem p = problem({{"a", 2.0}, {"b", 1.0}, {"m", c.m}, {"q", c.q}}, seed);
      const Diagnosis d = diagnose(p, candidates(), settings, runners());
      const std::string answer = d.verdict == "mechanism" ? d.mechanism : d.verdict;
      ++named[c.truth + " -> " + answer];
      if (c.truth == "press") {
        ++press_trials;
        press_seen_refitted += screening_of(d, "press").chi2_drop > settings.screen_threshold;
        press_seen_held += screening_of(d, "press").chi2_drop_fixed_base > settings.screen_threshold;
      }
    }
  std::string table;
  for (const auto& [k, n] : named) table += k + ": " + std::to_string(n) + "\n";
  INFO(table << "press screened in: refitted " << press_seen_refitted << ", held " << press_seen_held << " of " << press_trials);
  // Concealed mechanisms: named in at least 10 of their 12 recordings sets, the other never.
  CHECK(named["press -> press"] >= 10);
  CHECK(named["decoy -> decoy"] >= 10);
  CHECK(named["press -> decoy"] == 0);
  CHECK(named["decoy -> press"] == 0);
  // Controls: a false mechanism at most 3 times in 20 (each refit has a 5 % false-alarm rate, two
  // candidates may be refitted: about 10 % at most; 4 or more of 20 at 10 % has probability 13 %, at
  // 5 % 1.6 %), and "none" (the base model fits) in most of the rest.
  CHECK(named["none -> press"] + named["none -> decoy"] <= 3);
  CHECK(named["none -> none"] >= 15);
  // The screening with the base parameters refitted finds the press far more often than with them held.
  CHECK(press_seen_refitted >= 10);
  CHECK(press_seen_refitted > press_seen_held);
}

TEST_CASE("diagnosis: each peak load calibrated alone predicts the other better once the concealed mechanism is on",
          "[sim][calibrate][diagnose]") {
  // One recording to 5 kN and one to 10 kN: the press (a frame in series) shows half its effect at the
  // lower peak, so no setting of the base parameters fits both peaks, and a calibration on one peak
  // mispredicts the other; with the press free, it predicts it. Controls (no press): the held-out
  // peak is predicted within the noise, and the answer is not a mechanism.
  DiagnosisSettings settings;
  int named = 0, better = 0, trials = 0, control_none = 0, control_fine = 0, controls = 0;
  std::string table;
  for (int k = 0; k < 6; ++k) {
    const CalibrationProblem p = problem({{"a", 2.0}, {"b", 1.0}, {"m", 1.5}}, 5001 + static_cast<std::uint64_t>(k), {5e3, 1e4});
    const Diagnosis d = diagnose(p, candidates(), settings, runners());
    ++trials;
    REQUIRE(d.held_out_baseline.parts.size() == 4);  // two peaks, two branches
    CHECK(d.held_out_baseline.parts[0].part == "peak_5000N");
    CHECK(d.held_out_baseline.features_peaks == 12);
    if (d.verdict == "mechanism" && d.mechanism == "press") {
      ++named;
      REQUIRE(d.held_out_answer.model == "press");
      better += d.held_out_answer.chi2_peaks < d.held_out_baseline.chi2_peaks;
      table += "press: held-out peaks chi2 " + std::to_string(d.held_out_baseline.chi2_peaks) + " -> " + std::to_string(d.held_out_answer.chi2_peaks) + "\n";
    }
  }
  for (int k = 0; k < 6; ++k) {
    const CalibrationProblem p = problem({{"a", 2.0}, {"b", 1.0}}, 6001 + static_cast<std::uint64_t>(k), {5e3, 1e4});
    const Diagnosis d = diagnose(p, candidates(), settings, runners());
    ++controls;
    control_none += d.verdict == "none";
    // Predicted within the noise: chi2 per held-out feature below 2 (its mean is about 1).
    control_fine += d.held_out_baseline.chi2_peaks < 2.0 * double(d.held_out_baseline.features_peaks);
    CHECK(d.held_out_answer.model.empty() == (d.verdict != "mechanism"));
    table += "control: held-out peaks chi2 " + std::to_string(d.held_out_baseline.chi2_peaks) + ", verdict " + d.verdict + "\n";
  }
  INFO(table);
  CHECK(named >= 5);
  CHECK(better == named);
  CHECK(control_none >= 5);
  CHECK(control_fine >= 5);
}

TEST_CASE("fit_part: one recording's features alone give that recording's parameters", "[sim][calibrate]") {
  // Two recordings made with different a (the stand-in's recordings share the truth, so here the second
  // recording's features are replaced by those of a = 2.6): the calibration on all of them lands in
  // between; on each alone, near each's own a.
  CalibrationProblem p = problem({{"a", 1.6}, {"b", 1.0}}, 7001);
  const auto other = simulate({{"a", 2.6}, {"b", 1.0}}, 7002);
  p.recordings[1].features.assign(other.begin() + kFeatures, other.end());
  const CampaignResult r = run_campaign(p, runners()("baseline", p));
  std::vector<bool> first(2 * kFeatures, false), second(2 * kFeatures, false);
  for (int f = 0; f < kFeatures; ++f) first[static_cast<size_t>(f)] = second[static_cast<size_t>(kFeatures + f)] = true;
  const PartialFit a = fit_part(p, r, first), b = fit_part(p, r, second);
  INFO("all " << r.parameters[0].best << ", first " << a.best[0] << " [" << a.parameters[0].lo95 << ", " << a.parameters[0].hi95
              << "], second " << b.best[0] << " [" << b.parameters[0].lo95 << ", " << b.parameters[0].hi95 << "]");
  CHECK(a.features == kFeatures);
  CHECK(std::abs(a.best[0] - 1.6) < 0.25);
  CHECK(std::abs(b.best[0] - 2.6) < 0.25);
  CHECK(a.parameters[0].hi95 < b.parameters[0].lo95);  // the two parts disagree
  CHECK_THROWS(fit_part(p, r, std::vector<bool>(2 * kFeatures, false)));
  CHECK_THROWS(fit_part(p, r, std::vector<bool>(3, true)));
}

TEST_CASE("diagnosis: refits that continue the baseline reach the verdicts of refits from scratch with fewer runs",
          "[sim][calibrate][diagnose]") {
  struct Case {
    std::string truth;
    double m, q;
  };
  const Case cases[] = {{"none", 0, 0}, {"press", 1.5, 0}, {"decoy", 0, 1.5}};
  int agree = 0, right_continued = 0, right_scratch = 0, trials = 0;
  size_t runs_continued = 0, runs_scratch = 0;
  std::string table;
  for (const Case& c : cases)
    for (int k = 0; k < 4; ++k) {
      const CalibrationProblem p = problem({{"a", 2.0}, {"b", 1.0}, {"m", c.m}, {"q", c.q}}, 8001 + static_cast<std::uint64_t>(k));
      std::string answer[2];
      for (int mode = 0; mode < 2; ++mode) {
        DiagnosisSettings s;
        s.refit_from_baseline = mode == 0;
        size_t refit_runs = 0;
        const RunnerFactory inner = runners();
        const RunnerFactory counting = [&](const std::string& label, const CalibrationProblem& q) -> TaskRunner {
          const TaskRunner r = inner(label, q);
          const bool refit = label.rfind("refit_", 0) == 0;
          return [r, refit, &refit_runs](const std::vector<EvaluationTask>& t, std::vector<EvaluationResult>& res,
                                         const std::function<void(size_t)>& done) {
            if (refit) refit_runs += t.size();
            r(t, res, done);
          };
        };
        const Diagnosis d = diagnose(p, candidates(), s, counting);
        answer[mode] = d.verdict == "mechanism" ? d.mechanism : d.verdict;
        (mode == 0 ? runs_continued : runs_scratch) += refit_runs;
        for (const auto& [cand, r] : d.refits) {
          // The continued refit holds the baseline's best fit, with the mechanism off, as its start.
          const auto start = std::find_if(r.points.begin(), r.points.end(), [](const PointRecord& x) { return x.stage == "start"; });
          REQUIRE(start != r.points.end());
          std::vector<double> expect = d.baseline.points[d.baseline.best_point].values;
          expect.push_back(cand.null_value);
          CHECK(start->values == expect);
          if (mode == 0) CHECK(r.scatter_packs == d.baseline.scatter_packs);
        }
      }
      ++trials;
      agree += answer[0] == answer[1];
      right_continued += answer[0] == c.truth;
      right_scratch += answer[1] == c.truth;
      table += c.truth + ": continued " + answer[0] + ", scratch " + answer[1] + "\n";
    }
  INFO(table << "refit runs: continued " << runs_continued << ", scratch " << runs_scratch);
  CHECK(right_continued >= right_scratch - 1);
  CHECK(right_continued >= 10);
  CHECK(agree >= 10);
  CHECK(2 * runs_continued < runs_scratch);
}

TEST_CASE("diagnosis: a base parameter whose steps fail is taken the other way or held, and the diagnosis goes on",
          "[sim][calibrate][diagnose]") {
  // In the base parameters' effect stage, runs fail with a above the baseline's best fit (so a's step
  // up fails and its step down is taken) and with b anywhere but there (so b's steps fail both ways),
  // as runs pulverise around a baseline that fits only at the edge of what its model can do.
  struct Best {
    bool known = false;
    double a = 0.0, b = 0.0;
  };
  auto best = std::make_shared<Best>();
  const RunnerFactory base_runners = runners();
  const RunnerFactory failing = [best, base_runners](const std::string& label, const CalibrationProblem& p) -> TaskRunner {
    TaskRunner run = base_runners(label, p);
    if (label != "screen_base") return run;
    return [best, run](const std::vector<EvaluationTask>& tasks, std::vector<EvaluationResult>& results,
                       const std::function<void(size_t)>& done) {
      if (!best->known) best->known = true, best->a = tasks.back().values[0], best->b = tasks.front().values[1];
      run(tasks, results, done);
      for (size_t i = 0; i < tasks.size(); ++i)
        if (tasks[i].values[0] > best->a || tasks[i].values[1] != best->b) {
          results[i].ok = false;
          results[i].error = "stopped: the sample pulverised";
        }
    };
  };
  const CalibrationProblem p = problem({{"a", 2.0}, {"b", 1.0}, {"m", 1.5}, {"q", 0.0}}, 3001);
  Diagnosis d;
  REQUIRE_NOTHROW(d = diagnose(p, candidates(), DiagnosisSettings{}, failing));
  REQUIRE(d.base_steps.size() == 2);
  CHECK_FALSE(d.base_steps[0].held);
  CHECK(d.base_steps[0].step_unit == Approx(-0.1));
  CHECK(d.base_steps[0].errors.size() == 1);
  CHECK(d.base_steps[1].held);
  CHECK(d.base_steps[1].errors.size() == 2);
  bool said = false;
  for (const auto& n : d.notes) said = said || n.find("the base parameter b is held") != std::string::npos;
  CHECK(said);
  // Every candidate was screened, b did not move in any screening, and a verdict was reached.
  for (const auto& s : d.screening) {
    CHECK(s.ok);
    REQUIRE(s.base_shift.size() == 2);
    CHECK(s.base_shift[1] == 0.0);
  }
  CHECK((d.verdict == "mechanism" || d.verdict == "none" || d.verdict == "unexplained"));
  const nlohmann::json j = to_json(d, p);
  CHECK(j["base_effect"][1]["held"].get<bool>());
}

TEST_CASE("diagnosis: a candidate whose screening runs fail is screened again nearer its null, and still found",
          "[sim][calibrate][diagnose]") {
  // The press's screening runs fail at m above 0.3 (its setting 1.0 and the first retry, 0.5, fail;
  // the second, 0.25, runs), as a baseline at the edge of pulverising fails at any strong push. The
  // press is concealed at 1.5: the weaker screening must still send it to the refit, which names it.
  const RunnerFactory base_runners = runners();
  const RunnerFactory failing = [base_runners](const std::string& label, const CalibrationProblem& p) -> TaskRunner {
    TaskRunner run = base_runners(label, p);
    if (label != "screen_press") return run;
    return [run](const std::vector<EvaluationTask>& tasks, std::vector<EvaluationResult>& results, const std::function<void(size_t)>& done) {
      run(tasks, results, done);
      for (size_t i = 0; i < tasks.size(); ++i)
        if (tasks[i].values.back() > 0.3) results[i].ok = false, results[i].error = "stopped: the sample pulverised";
    };
  };
  int named = 0;
  for (std::uint64_t seed : {3001u, 3002u, 3003u}) {
    const CalibrationProblem p = problem({{"a", 2.0}, {"b", 1.0}, {"m", 1.5}, {"q", 0.0}}, seed);
    const Diagnosis d = diagnose(p, candidates(), DiagnosisSettings{}, failing);
    const ScreenResult& press = screening_of(d, "press");
    REQUIRE(press.ok);
    CHECK(press.screened_at == Approx(0.25));
    REQUIRE(press.failed_settings.size() == 2);
    CHECK(press.failed_settings[0] == Approx(1.0));
    CHECK(press.failed_settings[1] == Approx(0.5));
    CHECK(press.chi2_drop > DiagnosisSettings{}.screen_threshold);
    CHECK(screening_of(d, "decoy").failed_settings.empty());
    named += d.verdict == "mechanism" && d.mechanism == "press";
    const nlohmann::json j = to_json(d, p);
    CHECK(j["screening"][0]["screened_at"].get<double>() == Approx(0.25));
    CHECK(j["screening"][0]["failed_settings"].size() == 2);
  }
  CHECK(named == 3);
  // A candidate that fails at every setting tried (three) is reported with its error, not refitted.
  const RunnerFactory always = [base_runners](const std::string& label, const CalibrationProblem& p) -> TaskRunner {
    TaskRunner run = base_runners(label, p);
    if (label != "screen_press") return run;
    return [run](const std::vector<EvaluationTask>& tasks, std::vector<EvaluationResult>& results, const std::function<void(size_t)>& done) {
      run(tasks, results, done);
      for (auto& r : results) r.ok = false, r.error = "stopped: the sample pulverised";
    };
  };
  const CalibrationProblem p = problem({{"a", 2.0}, {"b", 1.0}, {"m", 1.5}, {"q", 0.0}}, 3001);
  const Diagnosis d = diagnose(p, candidates(), DiagnosisSettings{}, always);
  const ScreenResult& press = screening_of(d, "press");
  CHECK_FALSE(press.ok);
  CHECK(press.failed_settings.size() == 3);
  CHECK(press.error.find("pulverised") != std::string::npos);
  for (const auto& [c, r] : d.refits) CHECK(c.name != "press");
}

TEST_CASE("diagnosis: a baseline whose best fit cannot be run is said to fit at the edge of its model, and the diagnosis goes on",
          "[sim][calibrate][diagnose]") {
  // Runs with a above 2.5 fail on the first pack; the recordings, made at a = 2.7, pull the baseline
  // there: its posterior lies mostly beyond where runs succeed, and its best fit is a point that ran.
  const RunnerFactory base_runners = runners();
  const RunnerFactory failing = [base_runners](const std::string& label, const CalibrationProblem& p) -> TaskRunner {
    TaskRunner run = base_runners(label, p);
    return [run](const std::vector<EvaluationTask>& tasks, std::vector<EvaluationResult>& results, const std::function<void(size_t)>& done) {
      run(tasks, results, [](size_t) {});
      for (size_t i = 0; i < tasks.size(); ++i) {
        if (tasks[i].values[0] > 2.5 && tasks[i].seed == 1) results[i].ok = false, results[i].error = "stopped: the sample pulverised";
        done(i);
      }
    };
  };
  const CalibrationProblem p = problem({{"a", 2.7}, {"b", 1.0}, {"m", 0.0}, {"q", 0.0}}, 3001);
  Diagnosis d;
  REQUIRE_NOTHROW(d = diagnose(p, candidates(), DiagnosisSettings{}, failing));
  const PointRecord& best = d.baseline.points[d.baseline.best_point];
  CHECK(best.ok);
  CHECK(best.values[0] <= 2.5);
  bool said = false;
  for (const auto& n : d.notes) said = said || n.find("fits only at the edge of what the base model can run") != std::string::npos;
  CHECK(said);
  CHECK(d.baseline.infeasible_mass >= 0.5);
  CHECK((d.verdict == "mechanism" || d.verdict == "none" || d.verdict == "unexplained"));
  // Control: recordings made well inside (a = 1.5), the same failures above 2.5: nothing said.
  Diagnosis inside;
  REQUIRE_NOTHROW(inside = diagnose(problem({{"a", 1.5}, {"b", 1.0}, {"m", 0.0}, {"q", 0.0}}, 3001), candidates(), DiagnosisSettings{}, failing));
  for (const auto& n : inside.notes) CHECK(n.find("fits only at the edge") == std::string::npos);
  CHECK(inside.baseline.infeasible_mass < 0.5);
}

TEST_CASE("diagnosis: the refits stop once one names its mechanism and fits within the noise, with the same verdict",
          "[sim][calibrate][diagnose]") {
  // Every candidate passes the screening (threshold below any score), so both are refitted unless the
  // first one's refit names its mechanism and fits within the noise.
  struct Case {
    std::string truth;
    double m, q;
  };
  const Case cases[] = {{"none", 0, 0}, {"press", 1.5, 0}, {"decoy", 0, 1.5}};
  int stopped = 0, named_trials = 0;
  for (const Case& c : cases)
    for (int k = 0; k < 3; ++k) {
      const CalibrationProblem p = problem({{"a", 2.0}, {"b", 1.0}, {"m", c.m}, {"q", c.q}}, 9101 + static_cast<std::uint64_t>(k));
      Diagnosis d[2];
      for (int mode = 0; mode < 2; ++mode) {
        DiagnosisSettings s;
        s.screen_threshold = -1.0;
        s.stop_when_fitted = mode == 0;
        d[mode] = diagnose(p, candidates(), s, runners());
      }
      INFO(c.truth << " seed " << k << ": " << d[0].verdict << " " << d[0].mechanism << " / " << d[1].verdict << " "
                   << d[1].mechanism);
      CHECK(d[1].refits.size() == 2);  // --every-refit: both
      CHECK(d[1].not_refitted.empty());
      CHECK(d[0].verdict == d[1].verdict);
      CHECK(d[0].mechanism == d[1].mechanism);
      REQUIRE_FALSE(d[0].refits.empty());
      const auto& first = d[0].refits.front();
      const bool first_named = d[0].verdict == "mechanism" && d[0].mechanism == first.first.name;
      const bool first_fits = first.second.misfit["total"]["p_value"].get<double>() >= 0.05;
      if (d[0].refits.size() == 1) {
        // Stopped: only after a named mechanism whose refit fits, the other listed and noted.
        ++stopped;
        CHECK(first_named);
        CHECK(first_fits);
        REQUIRE(d[0].not_refitted.size() == 1);
        CHECK(d[0].not_refitted[0] == d[1].refits[1].first.name);
        CHECK(std::any_of(d[0].notes.begin(), d[0].notes.end(),
                          [](const std::string& n) { return n.find("so the refits stopped") != std::string::npos; }));
      } else {
        CHECK(d[0].not_refitted.empty());
      }
      if (c.truth != "none") ++named_trials;
      if (c.truth == "none") CHECK(d[0].refits.size() == 2);  // nothing named: no stop
    }
  CHECK(stopped >= named_trials - 1);  // the concealed mechanism is found and fits in nearly every trial
}

TEST_CASE("diagnosis: a candidate whose effect the base parameters make is said to be hidden at its screening setting, others not",
          "[sim][calibrate][diagnose]") {
  // "mimic" moves the curve as a higher a does: concealed, the baseline absorbs it whole, and no
  // recording of this test can tell it from the base model. The decoy has an effect of its own; the
  // press is mostly what a lower a does, plus a part of its own.
  auto with_mimic = candidates();
  with_mimic.push_back({"mimic", "what a higher a does", {}, {"g", 0.0, 2.0, false}, 1.0, 0.0, ""});
  const DiagnosisSettings settings;
  int nones = 0;
  for (std::uint64_t seed : {5001u, 5002u, 5003u}) {
    const Diagnosis d = diagnose(problem({{"a", 2.0}, {"b", 1.0}, {"g", 1.0}}, seed), with_mimic, settings, runners());
    const ScreenResult &mimic = screening_of(d, "mimic"), &decoy = screening_of(d, "decoy"), &press = screening_of(d, "press");
    INFO("seed " << seed << ": effect / beyond the base: mimic " << mimic.effect_chi2 << " / " << mimic.distinct_chi2 << ", decoy "
                 << decoy.effect_chi2 << " / " << decoy.distinct_chi2 << ", press " << press.effect_chi2 << " / " << press.distinct_chi2);
    // Each moves the curve plainly at its setting: the mimic is not hidden for want of an effect.
    for (const ScreenResult* x : {&mimic, &decoy, &press}) {
      CHECK(x->effect_chi2 > 10 * settings.screen_threshold);
      CHECK(x->distinct_chi2 <= x->effect_chi2);
    }
    // The base parameters make nearly all of the mimic's effect (the quadratic term of a is left), a
    // part of the press's, little of the decoy's.
    CHECK(mimic.distinct_chi2 < 0.05 * mimic.effect_chi2);
    CHECK(mimic.distinct_chi2 < settings.screen_threshold);
    CHECK(decoy.distinct_chi2 > 0.3 * decoy.effect_chi2);
    CHECK(press.distinct_chi2 < 0.9 * press.effect_chi2);
    CHECK(press.distinct_chi2 > settings.screen_threshold);
    // The verdict never names the mimic (these recordings are a control for the other two, whose
    // false alarms the first test bounds); it says which candidates they hide, and only those.
    CHECK(d.mechanism != "mimic");
    nones += d.verdict == "none";
    std::string note;
    for (const auto& n : d.notes)
      if (n.find("hidden by the base parameters") != std::string::npos) note = n;
    CHECK(note.find("mimic") != std::string::npos);
    CHECK(note.find("decoy") == std::string::npos);
    CHECK(note.find("press") == std::string::npos);
  }
  CHECK(nones >= 2);
}

TEST_CASE("diagnosis: the screening's chaos share is what a candidate of noise alone gives, and nothing for a steady effect",
          "[sim][calibrate][diagnose]") {
  // The scrambler moves each run by noise of its own (a different crushing sequence) and the seed mean
  // by nothing on average: what it leaves beyond the base parameters is chaos, and the chaos share
  // must account for it on average over independent sets of packing seeds. The decoy's effect is the
  // same on every seed: no chaos.
  std::vector<Candidate> cs = {candidates()[1], {"scrambler", "noise of its own", {}, {"z", 0.0, 2.0, false}, 1.0, 0.0, ""}};
  const DiagnosisSettings settings;
  double distinct = 0.0, chaos = 0.0;
  int hidden = 0;
  const int trials = 8;
  for (int k = 0; k < trials; ++k) {
    CalibrationProblem p = problem({{"a", 2.0}, {"b", 1.0}}, 6001 + static_cast<std::uint64_t>(k));
    const std::uint64_t s0 = 100 + 10 * static_cast<std::uint64_t>(k);
    p.seeds = {s0, s0 + 1, s0 + 2, s0 + 3};  // four seeds, none of the scatter packs'
    const Diagnosis d = diagnose(p, cs, settings, runners());
    const ScreenResult &decoy = screening_of(d, "decoy"), &scrambler = screening_of(d, "scrambler");
    INFO("trial " << k << ": scrambler " << scrambler.distinct_chi2 << " beyond the base, chaos " << scrambler.distinct_chaos_chi2
                  << "; decoy " << decoy.distinct_chi2 << ", chaos " << decoy.distinct_chaos_chi2);
    CHECK(decoy.distinct_chaos_chi2 < 1e-9 * decoy.distinct_chi2);
    CHECK(decoy.distinct_chi2 > settings.screen_threshold);
    CHECK(scrambler.distinct_chaos_chi2 <= scrambler.distinct_chi2);
    distinct += scrambler.distinct_chi2 / trials;
    chaos += scrambler.distinct_chaos_chi2 / trials;
    for (const auto& n : d.notes)
      if (n.find("hidden by the base parameters") != std::string::npos) {
        CHECK(n.find("decoy") == std::string::npos);
        hidden += n.find("scrambler") != std::string::npos;
      }
  }
  INFO("scrambler on average: " << distinct << " beyond the base, of which chaos " << chaos << "; noted hidden in " << hidden << " of " << trials);
  // Chaos is most of what the scrambler leaves (the share is capped at the whole), and its χ² beyond
  // the base is large enough that ignoring the chaos would call it visible.
  CHECK(distinct > 2 * settings.screen_threshold);
  CHECK(chaos > 0.5 * distinct);
  CHECK(hidden >= trials / 2);
}
