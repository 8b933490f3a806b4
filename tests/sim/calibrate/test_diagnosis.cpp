// The diagnosis on a stand-in simulator whose physics is known: two base parameters (a, b) and two
// candidate mechanisms, "press" (its effect mostly what a lower a does, as a press frame in series
// looks like a softer sample, plus a part of its own) and "decoy" (an effect of its own). Recordings are
// made from other packing seeds with one mechanism on at two magnitudes, or none (negative controls):
// the diagnosis must name the concealed one, not the other, and say "none" on the controls at about
// the rate its 5 % threshold allows. The screening with the base parameters refitted must see the
// press where holding them at the baseline (which absorbed most of it) does not.
#include <catch2/catch.hpp>
#include <cmath>
#include <map>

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

std::vector<double> simulate(const std::map<std::string, double>& v, std::uint64_t seed) {
  auto get = [&](const char* k) { return v.count(k) ? v.at(k) : 0.0; };
  const auto one = response(get("a"), get("b"), get("m"), get("q"));
  stats::SplitMix rng(seed * 7919 + 3);
  auto normal = [&] { return std::sqrt(-2 * std::log(1 - rng.uniform())) * std::cos(2 * M_PI * rng.uniform()); };
  std::vector<double> y;
  for (int r = 0; r < kRecordings; ++r) {
    const double common = 0.08 * normal();
    for (int f = 0; f < kFeatures; ++f) y.push_back(one[f] + common + 0.05 * normal());
  }
  return y;
}

CalibrationProblem problem(const std::map<std::string, double>& truth, std::uint64_t recording_seed) {
  CalibrationProblem p;
  p.seeds = {1, 2};
  p.scatter_seeds = {3, 4, 5, 6, 7, 8};
  p.spec.load_levels = {0.1, 0.5, 0.9};
  p.spec.unload_levels = {0.5, 0.05};
  p.parameters = {{"a", 1.0, 3.0, false}, {"b", 0.1, 10.0, true}};
  const auto y = simulate(truth, recording_seed);
  for (int r = 0; r < kRecordings; ++r) {
    RecordingInput in;
    in.spec = p.spec;
    in.peak_force_N = 1e4;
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
    return [params](const std::vector<EvaluationTask>& tasks, std::vector<EvaluationResult>& results,
                    const std::function<void(size_t)>& done) {
      results.resize(tasks.size());
      for (size_t i = 0; i < tasks.size(); ++i) {
        std::map<std::string, double> v;
        for (size_t j = 0; j < params.size(); ++j) v[params[j].key] = tasks[i].values[j];
        results[i].ok = true;
        results[i].features = simulate(v, tasks[i].seed);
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
