// The campaign on a stand-in simulator whose answer is known: features that depend on two of three
// parameters, plus a pack-to-pack deviation drawn from the packing seed (a common shift and a part
// of its own per feature, as between real packs). The recordings come from other seeds. The 95 %
// intervals must cover the truth at about their stated rate, the parameter the features ignore must
// be reported undetermined, and the campaign must not depend on the order in which runs finish.
#include <catch2/catch.hpp>
#include <cmath>
#include <memory>

#include "ballast/sim/calibrate/campaign.h"
#include "ballast/sim/calibrate/statistics.h"
#include "ballast/sim/sim_error.h"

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

TEST_CASE("a campaign continuing another takes over its points and scatter, runs only its own stages and still covers the truth",
          "[sim][calibrate]") {
  // The first campaign frees a and b; the second also c (which the features ignore, as a candidate
  // mechanism without effect), starting from the first's points at c = 0 and its scatter.
  const std::vector<double> truth = {2.2, 0.7};
  int cover_a = 0, cover_b = 0, c_undetermined = 0, first_a = 0, first_b = 0;
  const int trials = 10;
  for (int t = 0; t < trials; ++t) {
    CalibrationProblem first = problem({truth[0], truth[1], 0.0}, 5000 + static_cast<std::uint64_t>(t));
    first.parameters.pop_back();
    const CampaignResult a = run_campaign(first, runner(false));
    first_a += a.parameters[0].lo95 <= truth[0] && truth[0] <= a.parameters[0].hi95;
    first_b += a.parameters[1].lo95 <= truth[1] && truth[1] <= a.parameters[1].hi95;
    CalibrationProblem second = problem({truth[0], truth[1], 0.0}, 5000 + static_cast<std::uint64_t>(t));
    second.design_points = second.zoom_points = 6;
    second.posterior_points = 5;
    PriorRuns prior;
    prior.from = "the first campaign";
    for (PointRecord pt : a.points) {
      pt.values.push_back(0.0);
      pt.stage = "first " + pt.stage;
      prior.points.push_back(pt);
    }
    prior.scatter_cov = a.scatter_cov;
    prior.scatter_packs = a.scatter_packs;
    prior.shrinkage = a.shrinkage;
    size_t runs = 0, scatter_runs = 0;
    const TaskRunner counting = [&](const std::vector<EvaluationTask>& tasks, std::vector<EvaluationResult>& results,
                                    const std::function<void(size_t)>& done) {
      for (const auto& x : tasks) scatter_runs += x.seed > 2;
      runner(false, &runs)(tasks, results, done);
    };
    const CampaignResult r = run_campaign(second, counting, {}, &prior);
    CHECK(runs == campaign_runs(second, &prior));
    CHECK(runs == (6 + 6 + 5 + 1) * 2);
    CHECK(scatter_runs == 0);
    CHECK(r.scatter_packs == a.scatter_packs);
    CHECK(r.points.size() == a.points.size() + 18);
    CHECK(r.taken_over == a.points.size());
    cover_a += r.parameters[0].lo95 <= truth[0] && truth[0] <= r.parameters[0].hi95;
    cover_b += r.parameters[1].lo95 <= truth[1] && truth[1] <= r.parameters[1].hi95;
    c_undetermined += !r.parameters[2].determined;
  }
  INFO("covered a " << cover_a << ", b " << cover_b << " of " << trials << " (the first campaign: " << first_a << ", " << first_b
                     << "); c undetermined " << c_undetermined);
  // As often as the first campaign's own intervals (within one), and at least 7 of 10 (at a true 95 %
  // rate, fewer than 8 happens with probability 1 %).
  CHECK(cover_a >= std::max(7, first_a - 1));
  CHECK(cover_b >= std::max(7, first_b - 1));
  CHECK(c_undetermined >= 9);
}

TEST_CASE("a campaign refuses points or a scatter taken over that do not fit its problem", "[sim][calibrate]") {
  const CalibrationProblem p = problem({2.0, 1.0, 0.5}, 2100);
  PriorRuns prior;
  prior.from = "elsewhere";
  PointRecord pt;
  pt.values = {2.0, 1.0};  // two values for three parameters
  pt.seeds = p.seeds;
  prior.points = {pt};
  CHECK_THROWS_AS(run_campaign(p, runner(false), {}, &prior), InputError);
  prior.points[0].values.push_back(0.5);
  prior.points[0].seeds = {7, 8};
  CHECK_THROWS_AS(run_campaign(p, runner(false), {}, &prior), InputError);
  prior.points.clear();
  prior.scatter_cov.assign(5, 1.0);
  CHECK_THROWS_AS(run_campaign(p, runner(false), {}, &prior), InputError);
}

TEST_CASE("a campaign whose posterior mode cannot be run takes the run point of lowest chi2 as its best fit", "[sim][calibrate]") {
  // The first runs of the posterior's mode fail on the first pack (it pulverises where no run before
  // had failed, so nothing could have told), and the best fit must be a point that ran, with its
  // curves.
  const CalibrationProblem p = problem({2.0, 1.0, 0.5}, 101);
  auto first_best = std::make_shared<bool>(true);
  const TaskRunner failing = [first_best](const std::vector<EvaluationTask>& tasks, std::vector<EvaluationResult>& results,
                                          const std::function<void(size_t)>& done) {
    results.resize(tasks.size());
    const bool failing_batch = !tasks.empty() && tasks.front().keep_curves && *first_best;
    for (size_t i = 0; i < tasks.size(); ++i) {
      results[i].ok = !failing_batch || tasks[i].seed != 1;
      if (results[i].ok) results[i].features = simulate(tasks[i].values, tasks[i].seed);
      else results[i].error = "stopped: the sample pulverised";
      done(i);
    }
    if (failing_batch) *first_best = false;
  };
  const CampaignResult r = run_campaign(p, failing);
  const PointRecord& best = r.points[r.best_point];
  REQUIRE(best.ok);
  CHECK(best.stage == "best");
  CHECK(r.best_point == r.points.size() - 1);
  CHECK_FALSE(r.points[r.best_point - 1].ok);  // the mode's own point, failed
  CHECK(std::abs(best.values[0] - 2.0) < 0.2);
  // It is the lowest chi2 of the points that ran.
  for (const auto& pt : r.points)
    if (pt.ok) CHECK(pt.chi2 >= best.chi2 - 1e-9 * std::abs(best.chi2));
  bool said = false;
  for (const auto& n : r.notices) said = said || n.find("the posterior's mode could not be run") != std::string::npos;
  CHECK(said);
  CHECK(r.mode_failure == "stopped: the sample pulverised");
  CHECK(r.misfit.contains("total"));
}

namespace {
// Runs fail on the first pack where a > 2.2 (the sample pulverises), as a stiffer model would.
TaskRunner pulverising_above(double a_max) {
  return [a_max](const std::vector<EvaluationTask>& tasks, std::vector<EvaluationResult>& results, const std::function<void(size_t)>& done) {
    results.resize(tasks.size());
    for (size_t i = 0; i < tasks.size(); ++i) {
      results[i].ok = tasks[i].values[0] <= a_max || tasks[i].seed != 1;
      if (results[i].ok) results[i].features = simulate(tasks[i].values, tasks[i].seed);
      else results[i].error = "stopped: the sample pulverised";
      done(i);
    }
  };
}
}  // namespace

TEST_CASE("a campaign learns where its model cannot run: recordings beyond that edge cost few failed runs and "
          "are said to pull the model there, and recordings inside cost none after the design",
          "[sim][calibrate]") {
  for (std::uint64_t rec_seed : {101, 202, 303, 404}) {
    INFO("recording seed " << rec_seed);
    {  // The truth (a = 2.3) beyond the edge (2.2): the posterior is confined to where runs succeed.
      const CampaignResult r = run_campaign(problem({2.3, 1.0, 0.5}, rec_seed), pulverising_above(2.2));
      size_t after_design = 0, failed = 0;
      for (const auto& pt : r.points)
        if (pt.stage != "design") ++after_design, failed += !pt.ok;
      // Without the feasibility 22 of the 23 points after the design failed (the zoom's box and the
      // posterior's draws straddling the edge); with it 7-11 of 22-23.
      CHECK(failed < after_design / 2 + 1);
      const PointRecord& best = r.points[r.best_point];
      REQUIRE(best.ok);
      CHECK(best.values[0] <= 2.2);
      CHECK(best.values[0] > 2.0);
      CHECK(r.infeasible_mass > 0.5);
      bool said = false;
      for (const auto& n : r.notices) said = said || n.find("the posterior is confined to where the model runs") != std::string::npos;
      CHECK(said);
    }
    {  // Negative control: the truth (a = 1.4) well inside; the same failures above 2.2 change nothing.
      const CampaignResult r = run_campaign(problem({1.4, 1.0, 0.5}, rec_seed), pulverising_above(2.2));
      for (const auto& pt : r.points)
        if (pt.stage != "design") CHECK(pt.ok);
      CHECK(r.infeasible_mass < 0.001);
      CHECK(r.mode_failure.empty());
      CHECK(r.parameters[0].lo95 <= 1.4);
      CHECK(r.parameters[0].hi95 >= 1.4);
    }
  }
}
