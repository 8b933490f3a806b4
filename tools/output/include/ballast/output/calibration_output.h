// What `ballast calibrate` writes into its folder (docs/calibrate.md):
//   calibration.json   parameters with 95 % intervals, correlations, misfit by phase against the
//                      noise, the noise estimate per feature, every setting, seeds, tool version
//                      (written last: its presence means the set is complete)
//   evaluations.csv    every run: stage, point, seed, parameters, the point's misfit, breaks, steps
//   best/              the best fit's curves per peak and seed, and each recording as read (mm, kN)
//   report.html        recordings against the best fit with the seeds' band, residuals by phase,
//                      parameter traces and pair plots of the posterior
#pragma once
#include <nlohmann/json.hpp>
#include <string>

#include "ballast/sim/calibrate/campaign.h"

namespace ballast::output {

// The names in calibration.json that other commands read (report-index): "best" maps each free
// parameter to {value, lo95, hi95, determined}; "chi2_per_dof" is the misfit at the best fit.
namespace calibration_keys {
inline constexpr const char* best = "best";
inline constexpr const char* value = "value";
inline constexpr const char* lo95 = "lo95";
inline constexpr const char* hi95 = "hi95";
inline constexpr const char* determined = "determined";
inline constexpr const char* chi2_per_dof = "chi2_per_dof";
}  // namespace calibration_keys

// The calibration.json document (also what the tests compare between serial, MPI and resumed runs:
// everything but its "timing" member is a function of the inputs).
nlohmann::json calibration_json(const sim::CalibrationProblem& p, const sim::CampaignResult& r, const std::string& version);

// Writes every file above; `timing` (wall time, runs replayed from the journal, ranks, threads) goes
// into calibration.json's "timing".
void write_calibration_outputs(const std::string& dir, const sim::CalibrationProblem& p, const sim::CampaignResult& r,
                               const std::string& version, const nlohmann::json& timing);

}  // namespace ballast::output
