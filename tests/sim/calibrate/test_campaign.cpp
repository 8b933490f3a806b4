// The campaign on a stand-in simulator whose answer is known: features that depend on two of three
// parameters, plus a pack-to-pack deviation drawn from the packing seed (a common shift and a part
// of its own per feature, as between real packs). The recordings come from other seeds. The 95 %
// intervals must cover the truth at about their stated rate, the parameter the features ignore must
// be reported undetermined, and the campaign must not depend on the order in which runs finish.
#include <catch2/catch.hpp>
#include <cmath>

#include "ballast/sim/calibrate/campaign.h"
#include "ballast/sim/calibrate/statistics.h"

using namespace ballast::sim;

namespace {

// g(theta): six features from a (linear, 1..3) and b (log, 0.1..10); c (0..1) does nothing.
std::vector<double> response(const std::vector<double>& v) {
  const double a = v[0], lb = std::log(v[1]);
  return {a, a + 0.5 * lb, 2 * a - 0.3 * lb, 0.5 * a * a + lb, a + 0.1 * lb * lb, 3 - a + 0.8 * lb};
}

std::vector<double> pack_deviation(std::uint64_t seed) {
  stats::SplitMix rng(seed * 7919 + 3);
  auto normal = [&] { return std::sqrt(-2 * std::log(1 - rng.uniform())) * std::cos(2 * M_PI * rng.uniform()); };
  const double common = 0.08 * normal();
  std::vector<double> d(6);
  for (double& x : d) x = common + 0.05 * normal();
  return d;
}

std::vector<double> simulate(const std::vector<double>& v, std::uint64_t seed) {
  auto y = response(v);
  const auto d = pack_deviation(seed);
  for (size_t i = 0; i < y.size(); ++i) y[i] += d[i];
  return y;
}

CalibrationProblem problem(const std::vector<double>& truth, std::uint64_t recording_seed) {
  CalibrationProblem p;
  p.seeds = {1, 2};
  p.scatter_seeds = {3, 4, 5, 6, 7, 8};
  p.spec.load_levels = {0.1, 0.5, 0.9};
  p.spec.unload_levels = {0.5, 0.05};
  p.parameters = {{"a", 1.0, 3.0, false}, {"b", 0.1, 10.0, true}, {"c", 0.0, 1.0, false}};
  RecordingInput r;
  r.spec = p.spec;
  r.peak_force_N = 1e4;
  r.features = simulate(truth, recording_seed);
  r.sensor_cov.assign(36, 0.0);
  for (int i = 0; i < 6; ++i) r.sensor_cov[i * 7] = 1e-4;
  p.recordings.push_back(r);
  return p;
}

// Runs every task at once, reporting them in the order given (or reversed, as ranks finishing in
// another order would).
TaskRunner runner(bool reversed, size_t* runs = nullptr) {
  return [reversed, runs](const std::vector<EvaluationTask>& tasks, std::vector<EvaluationResult>& results,
                          const std::function<void(size_t)>& done) {
    results.resize(tasks.size());
    for (size_t k = 0; k < tasks.size(); ++k) {
      const size_t i = reversed ? tasks.size() - 1 - k : k;
      results[i].ok = true;
      results[i].features = simulate(tasks[i].values, tasks[i].seed);
      if (runs) ++*runs;
      done(i);
    }
  };
}

}  // namespace

TEST_CASE("calibration intervals cover the truth at about their rate, and an ignored parameter is undetermined", "[sim][calibrate]") {
  const std::vector<double> truth = {2.2, 0.7, 0.4};
  const int trials = 20;
  int cover_a = 0, cover_b = 0, c_undetermined = 0, a_determined = 0;
  for (int t = 0; t < trials; ++t) {
    const CalibrationProblem p = problem(truth, 1000 + static_cast<std::uint64_t>(t));
    size_t runs = 0;
    const CampaignResult r = run_campaign(p, runner(false, &runs));
    CHECK(runs == campaign_runs(p));
    const auto& a = r.parameters[0];
    const auto& b = r.parameters[1];
    const auto& c = r.parameters[2];
    cover_a += a.lo95 <= truth[0] && truth[0] <= a.hi95;
    cover_b += b.lo95 <= truth[1] && truth[1] <= b.hi95;
    c_undetermined += !c.determined;
    a_determined += a.determined && b.determined;
    CHECK(r.scatter_packs == 8);
  }
  INFO("covered a " << cover_a << ", b " << cover_b << " of " << trials << "; c undetermined " << c_undetermined);
  // At a true 95 % rate, fewer than 16 of 20 happens with probability 0.3 %.
  CHECK(cover_a >= 16);
  CHECK(cover_b >= 16);
  CHECK(c_undetermined >= 18);
  CHECK(a_determined == trials);
}

TEST_CASE("a misfit far beyond the noise shows in chi2 per dof, and a fitting model does not", "[sim][calibrate]") {
  CalibrationProblem good = problem({2.0, 1.0, 0.5}, 2000);
  const CampaignResult g = run_campaign(good, runner(false));
  CalibrationProblem bad = good;
  bad.recordings[0].features[3] += 2.0;  // one feature off by about 17 noise sd: no parameter explains it
  const CampaignResult b = run_campaign(bad, runner(false));
  CHECK(g.misfit["total"]["chi2_per_dof"].get<double>() < 3.0);
  CHECK(b.misfit["total"]["chi2_per_dof"].get<double>() > 5.0);
  CHECK(b.misfit["total"]["p_value"].get<double>() < 1e-3);
}

TEST_CASE("the campaign is the same whatever order its runs finish in", "[sim][calibrate]") {
  const CalibrationProblem p = problem({1.5, 3.0, 0.2}, 77);
  const CampaignResult x = run_campaign(p, runner(false)), y = run_campaign(p, runner(true));
  REQUIRE(x.parameters.size() == y.parameters.size());
  for (size_t i = 0; i < x.parameters.size(); ++i) {
    CHECK(x.parameters[i].best == y.parameters[i].best);
    CHECK(x.parameters[i].lo95 == y.parameters[i].lo95);
    CHECK(x.parameters[i].hi95 == y.parameters[i].hi95);
  }
  CHECK(x.misfit.dump() == y.misfit.dump());
}
