// The calibration campaign (docs/calibrate.md): batches of runs, each batch decided from the results
// of the ones before, so that the same results give the same campaign — on one core, on many, over
// MPI, or replayed from a journal after a crash.
//
//   1 design     a maximin Latin hypercube over the whole box of the free parameters (in [0,1]^p,
//                linear or logarithmic per parameter), every point run on every packing seed
//   2 scatter    the best point so far run on extra packs: the scatter between packs, measured
//   3 zoom       a Latin hypercube over the box that holds the posterior
//   4 posterior  points drawn from the posterior
//   5 best       the posterior's mode, run on every packing seed (its curves are kept)
// The prior is uniform over the part of the box where the model runs, as far as the points run so far
// tell (stats::Feasibility: a logistic boundary between the points that ran and those that failed),
// so that no zoom box, posterior draw or mode is put where samples fail (pulverise) for want of knowing.
// Between batches a quadratic response surface per feature (fitted to the seed-mean features) stands
// in for the simulator, and the posterior is integrated by quasi-Monte Carlo importance sampling of
// it (uniform prior over the box); NLopt's BOBYQA polishes the mode. The misfit of a feature vector
// y_sim (mean over n seeds) against the recording's y_rec is Gaussian with covariance
//   Σ = blockdiag_r(C_rr)        the recording's pack is another pack (one per recording)
//     + C / n                    the mean of the n simulated packs is off by the same draw for all
//     + S                        the sensors' noise (features.h sensor_covariance)
//     + diag(e²)                 the response surface's leave-one-out error (not for real runs)
// where C is the covariance between packs, measured on the scatter packs (statistics.h).
#pragma once
#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "ballast/sim/calibrate/evaluation.h"
#include "ballast/sim/calibrate/problem.h"

namespace ballast::sim {

// Runs a batch of tasks (in any order, anywhere) and fills `results` in the tasks' order; calls
// `done(i)` from the calling thread as task i finishes.
using TaskRunner = std::function<void(const std::vector<EvaluationTask>& tasks, std::vector<EvaluationResult>& results,
                                      const std::function<void(size_t)>& done)>;

struct CampaignProgress {
  std::string stage;
  size_t runs_done = 0, runs_total = 0;
  double best_chi2_per_dof = 0.0;  // the best seed-mean misfit so far (NaN before any)
  double elapsed_s = 0.0, eta_s = 0.0;
};

struct ParameterEstimate {
  std::string key;
  double best = 0.0;             // the posterior's mode (the best fit)
  double median = 0.0, lo95 = 0.0, hi95 = 0.0;
  double interval_fraction = 0.0;  // the 95 % interval's width over the whole range (in the parameter's scale)
  bool determined = false;       // interval_fraction <= 0.8
};

struct PointRecord {
  std::string stage;
  std::vector<double> values;
  std::vector<std::uint64_t> seeds;
  std::vector<EvaluationResult> runs;  // one per seed
  bool ok = false;
  std::vector<double> mean_features;
  double chi2 = 0.0;  // against the recordings with the final noise (NaN when a run failed)
  // Why the point is not ok: its first failed run's error (empty when every run succeeded).
  std::string first_error() const {
    for (const auto& r : runs)
      if (!r.ok) return r.error;
    return {};
  }
};

struct CampaignResult {
  std::vector<ParameterEstimate> parameters;
  std::vector<std::vector<double>> correlation;
  std::vector<PointRecord> points;
  size_t taken_over = 0;                    // the first points, taken over from a prior campaign (not run here)
  size_t best_point = 0;                    // the "best" stage's point in `points`
  std::string mode_failure;                 // why the posterior's mode could not be run (best_point is then the
                                            // run point of lowest chi2); empty when it ran
  // The share of the final posterior's mass, as the response surface extrapolates it over the box it
  // is trusted in, that lies where the runs say the model fails (stats::Feasibility):
  // the posterior is confined to where the model runs, and a large share says the recordings pull the
  // model to where it cannot run.
  double infeasible_mass = 0.0;
  std::vector<double> recording_features;   // y_rec, all recordings
  std::vector<double> scatter_sd;           // sqrt(diag C)
  std::vector<double> sensor_sd, surrogate_sd;
  std::vector<double> noise_covariance;     // Σ of a real run's seed mean (row-major, no surrogate term)
  std::vector<double> scatter_cov;          // C, the scatter between packs (row-major)
  // The scatter's tails, measured at the scatter point per group of recordings whose features are
  // the same runs' (stats::heavy_tailed_scatter on the group's features): the t's degrees of
  // freedom chosen by leave-one-out prediction and its gain in log-likelihood over the Gaussian's.
  // Reported, not used: the misfit's likelihood is Gaussian with C (docs/calibrate.md, "What C does
  // not capture").
  struct Tails {
    std::vector<size_t> recordings;  // indices into the problem's recordings
    double nu = 0.0, loo_gain = 0.0;
  };
  std::vector<Tails> tails;
  double shrinkage = 0.0;
  int scatter_packs = 0;
  nlohmann::json misfit;                    // by phase and in total at the best fit: chi2, dof, p-value
  nlohmann::json posterior;                 // samples for the pair plots, the boxes, effective sample size
  std::vector<std::string> notices;
};

// What a campaign takes over from one already run, so as not to run it again (a diagnosis's refit
// continues its baseline): points run on the same seeds, in this problem's parameters (the baseline's
// values with the candidate's parameter at its null setting, where the mechanism is off), which enter
// the response surface as if run here; the scatter between packs measured there (not measured again
// when given); and the box of the unit cube the design covers instead of the whole cube (the region
// the baseline's posterior left open, the new parameter over its range).
struct PriorRuns {
  std::string from;                   // whose they are, for the notice ("the baseline")
  std::vector<PointRecord> points;
  std::vector<double> scatter_cov;    // C, row-major features x features; empty: measure it
  double shrinkage = 0.0;
  int scatter_packs = 0;
  std::vector<double> design_lo, design_hi;  // in the unit cube; empty: the whole cube
};

CampaignResult run_campaign(const CalibrationProblem& p, const TaskRunner& runner,
                            const std::function<void(const CampaignProgress&)>& progress = {},
                            const PriorRuns* prior = nullptr);

// The number of runs the campaign will ask for (for progress lines and budgets).
size_t campaign_runs(const CalibrationProblem& p, const PriorRuns* prior = nullptr);

// χ² of seed-mean features against the recordings of `p` with the noise Σ of `noise` (another
// campaign's: a diagnosis compares its refits with the baseline under the baseline's noise, so that
// the difference is a likelihood ratio, not a change of Σ), weighted by p's phase weights.
// With `keep` (one flag per feature), only the kept features count (a part of the data: one peak's
// recordings, one branch).
double chi2_under(const CalibrationProblem& p, const CampaignResult& noise, const std::vector<double>& mean_features,
                  const std::vector<bool>& keep = {});

// A calibration on a part of the features (`keep`: one flag per feature) from a finished campaign's
// runs, with no new run: the response surface refitted to the campaign's points in the box it was
// trusted in, the misfit of the kept features alone under the campaign's noise restricted to them,
// the posterior integrated as the campaign's. A diagnosis calibrates each peak and each branch alone:
// base parameters that disagree between parts are a sign of missing physics, and the fit of one part
// predicts the others (held out).
struct PartialFit {
  std::vector<ParameterEstimate> parameters;
  std::vector<double> best;  // the posterior's mode, in the parameters' units
  size_t features = 0;       // kept (weight > 0)
  std::vector<std::string> notices;
};
PartialFit fit_part(const CalibrationProblem& p, const CampaignResult& r, const std::vector<bool>& keep);

}  // namespace ballast::sim
