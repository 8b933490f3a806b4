// Mismatch diagnosis (docs/diagnose.md): after the baseline calibration, where does the model miss
// the recordings, which left-out mechanism would explain it, and does turning it on and refitting
// improve the fit by more than the noise allows by chance?
//
//   locate    the baseline's misfit by phase and per feature, against the noise
//   screen    each candidate mechanism switched on at a moderate setting at the baseline's best fit,
//             on the campaign's packing seeds (common random numbers): the change of the features Δ
//             and the largest drop of χ² a step along it could give with the base parameters refitted
//             in the linear model (their effect J measured once by one step each): what Δ adds beyond
//             what the base parameters can do, the step kept on the side the mechanism can take
//   refit     the candidates whose screening drop passes the threshold, or, when the baseline misses
//             significantly, passes a low floor (at most `refits`, best first), each calibrated with
//             its parameter free beside the base parameters; they stop once one names its
//             mechanism and fits within the noise
//   verdict   a candidate whose refit lowers χ² at its best fit by more than 2.71 (both under the
//             baseline's noise; the refit starts at the baseline's best with the mechanism off, so a
//             nested refit is never worse than the baseline) (the 5 % point of
//             the 50:50 mixture of χ²₀ and χ²₁: the null puts the extra parameter on its bound,
//             mechanism off) is the answer, the largest drop first; none, and the baseline fits
//             (total p ≥ 0.05 and no phase below 0.05 / phases): "none"; none, and it does not:
//             "unexplained", with the phases that miss
#pragma once
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "ballast/sim/calibrate/campaign.h"

namespace ballast::sim {

struct Candidate {
  std::string name;     // "frame_compliance"
  std::string physics;  // what it is, in a sentence
  std::map<std::string, std::string> choices;  // mechanism choices it needs: {"normal_law", "elastoplastic"}
  FreeParameter parameter;                    // its parameter, free in the refit
  double screen_value = 0.0;                  // the moderate setting the screening runs
  // The setting at which the mechanism is off (the base model), where the refit starts: null_value,
  // or the base parameter null_same_as at its best fit (rock-steel friction equal to rock-rock).
  double null_value = 0.0;
  std::string null_same_as;
};

// The catalogue for the Hummel test: frame compliance, wall friction, Weibull strength scatter, a
// strength size effect, elasto-plastic contacts, rolling resistance, rate dependence (viscoelastic
// contacts on the laboratory's clock).
std::vector<Candidate> hummel_candidates();

// A problem with the candidate switched on (its choices made) and its parameter free.
CalibrationProblem with_candidate(const CalibrationProblem& base, const Candidate& c);

struct ScreenResult {
  Candidate candidate;
  bool ok = false;
  std::string error;              // the last failed setting's first error (kept when every setting failed)
  double screened_at = 0.0;       // the setting whose runs gave Δ: the candidate's screen_value, or a
                                  // weaker one when that failed (each failure halfway to the null)
  std::vector<double> failed_settings;  // the settings whose runs failed, in the order tried
  double chi2_drop = 0.0;  // the largest drop a step along Δ could give, the base parameters refitted (linear)
  double step = 0.0;       // that step, in units of the change to screened_at (at most 3 · 2^retries)
  std::vector<double> base_shift;   // the base parameters' steps with it, in units of their unit interval
  double chi2_drop_fixed_base = 0.0, step_fixed_base = 0.0;  // the same with the base parameters held
  // How visible the candidate is in these recordings at the setting screened (linear): effect_chi2 =
  // |L⁻¹Δ|², how far in χ² its setting moves the seed mean; distinct_chi2 = min over b in the box of
  // |L⁻¹(Δ − J b)|², the part of that the base parameters cannot make. Recordings made with the
  // mechanism at that setting and nothing else would score distinct_chi2 after the base parameters
  // absorbed what they can. Δ carries the runs' own chaos (another rock breaks first, another crushing
  // sequence follows): distinct_chaos_chi2 is the share of distinct_chi2 that chaos alone gives, from
  // the spread of Δ between the seeds (0 with one seed). Where distinct_chi2 less that share is under
  // the screening threshold, a mechanism of that strength is hidden by the base parameters.
  double effect_chi2 = 0.0, distinct_chi2 = 0.0, distinct_chaos_chi2 = 0.0;
  std::vector<double> delta;  // Δ per feature
};

struct DiagnosisSettings {
  int refits = 2;                     // candidates refitted at most
  double screen_threshold = 2.71;     // a candidate is refitted when its screening drop exceeds this,
  double screen_floor = 0.5;          // or this when the baseline misses significantly (best first)
  double significance_drop = 2.71;    // the refit's χ² drop that names a mechanism
  // A refit continues the baseline (true): the baseline's points, at the candidate's null setting,
  // enter its response surface and the baseline's scatter between packs is its noise, so it runs a
  // smaller design (the points per stage below) over the box the baseline's posterior was trusted in, with the
  // candidate's parameter over its whole range. false: each refit is a calibration of its own from
  // scratch (the whole box, its own scatter packs), several times the runs.
  bool refit_from_baseline = true;
  // The stages of a refit that continues the baseline, points per stage (design, zoom, posterior);
  // 0: 2p, 2p and p + 2 for the refit's p free parameters.
  int refit_design = 0, refit_zoom = 0, refit_posterior = 0;
  // Stop refitting once a refit names its mechanism and fits within the noise (total p >= 0.05 and
  // no phase significant, under its own noise): a later candidate, screened lower, could lower chi2
  // further by at most what that refit leaves, about its degrees of freedom. false: every candidate
  // chosen by the screening is refitted (up to `refits`).
  bool stop_when_fitted = true;
};

// What a refit of candidate c takes over from the baseline (DiagnosisSettings::refit_from_baseline):
// every baseline point at which c's null setting is inside c's range, with it appended (the
// baseline's best fit becomes the refit's "start" point), the baseline's scatter between packs, and
// the design's box; sets p's points per stage where p leaves them at 0. p: the refit's problem
// (with_candidate(base, c)).
PriorRuns baseline_as_prior(const CalibrationProblem& base, const CampaignResult& baseline, const Candidate& c,
                            const DiagnosisSettings& s, CalibrationProblem& p);

// One part of the data calibrated alone: one peak load's recordings, or one branch of every
// recording (loading: the loading phases and the peak; unloading: unloading and permanent). The part's
// fit (fit_part: from the model's campaign, no new run for the fit itself) is run for real on the
// campaign's seeds, and the rest of the data, held out, is predicted from it.
struct PartCheck {
  std::string kind;  // "peak" or "branch"
  std::string part;  // "peak_5000N", "loading", "unloading"
  PartialFit fit;
  bool ok = false;
  std::string error;
  // At the part's fit (real runs), under the baseline's noise: χ² of the part's own features and of
  // the held-out rest, and how many features each has.
  double chi2_fit = 0.0, chi2_held_out = 0.0;
  size_t features_fit = 0, features_held_out = 0;
};

struct HeldOut {
  std::string model;  // "baseline" or the candidate's name
  std::vector<PartCheck> parts;
  // Summed over the peak parts (recordings with two or more peak loads): how well each peak load is
  // predicted by a calibration on the others; the same for the branches.
  double chi2_peaks = 0.0, chi2_branches = 0.0;
  size_t features_peaks = 0, features_branches = 0;
  // Base parameters whose 95 % intervals are disjoint between the parts of one kind: a sign of
  // missing physics even where the overall fit looks fine.
  std::vector<std::string> disagreements;
};

// The held-out checks of a model (the baseline, or a refit with problem `p` and campaign `r`), scored
// under the baseline's noise; `runner` runs the parts' fits on p's seeds.
HeldOut held_out_checks(const CalibrationProblem& base, const CampaignResult& baseline, const std::string& model,
                        const CalibrationProblem& p, const CampaignResult& r, const TaskRunner& runner);

// A model's best fit run on every packing seed its campaign used (the seeds and the scatter seeds),
// reduced per peak load to a band: at each force level the crosshead travel from the seating point
// (the loading branch's first reach of seating_fraction x peak) on the loading and on the unloading
// branch, its mean and standard deviation between packs (a recording is another pack: about 95 % of
// recordings lie within mean ± 2 sd where the model is right).
struct CurveBand {
  std::string model;
  double peak_N = 0.0;
  int packs = 0;
  std::vector<double> load_force_N, load_mean_m, load_sd_m;
  std::vector<double> unload_force_N, unload_mean_m, unload_sd_m;
};
std::vector<CurveBand> curve_bands(const CalibrationProblem& p, const std::string& model, const std::vector<double>& values,
                                   const TaskRunner& runner);

struct Diagnosis {
  CampaignResult baseline;
  // The base parameters' effect at the baseline's best fit (the screening's Jacobian): per base
  // parameter the step taken, in units of its range (negative: downwards), or held (its steps within
  // its range all failed: the runs' errors; it does not move in the screening).
  struct BaseStep {
    std::string key;
    double step_unit = 0.0;
    bool held = false;
    std::vector<std::string> errors;
  };
  std::vector<BaseStep> base_steps;
  std::vector<ScreenResult> screening;                      // every candidate, in the catalogue's order
  std::vector<std::pair<Candidate, CampaignResult>> refits;  // refitted candidates
  // Per refit: its χ² under the baseline's noise at the better of its best fit and its start (the
  // baseline's best with the mechanism off; both real runs on the same packs), which that was, and
  // the drop from the baseline's χ² (same noise: a likelihood ratio).
  struct RefitScore {
    double chi2 = 0.0, drop = 0.0;
    std::string from;  // "best" or "start"
  };
  std::vector<RefitScore> refit_scores;
  bool refits_from_baseline = true;  // DiagnosisSettings::refit_from_baseline, as run
  // Candidates the screening chose but not refitted, because an earlier refit already fitted within
  // the noise (DiagnosisSettings::stop_when_fitted).
  std::vector<std::string> not_refitted;
  std::string verdict;       // "mechanism", "none" or "unexplained"
  std::string mechanism;     // the named candidate (verdict "mechanism")
  nlohmann::json located;    // phases and features whose misfit is significant at the baseline
  // χ²/dof at the baseline's and the answer's best fit, each under the noise measured at its own best
  // fit; and the answer's under the baseline's noise.
  double misfit_before = 0.0, misfit_after = 0.0, misfit_after_baseline_noise = 0.0;
  // Each peak load and each branch calibrated alone and the rest predicted: for the baseline, and
  // for the answer (verdict "mechanism").
  HeldOut held_out_baseline, held_out_answer;
  // The seed bands of the baseline's and the answer's best fits, per peak (for the report's overlays).
  std::vector<CurveBand> bands;
  std::vector<std::string> notes;
};

// The misfit by phase and feature of a campaign, flagged where it is significant (p < 0.05 / phases
// for a phase, |z| > 2.5 for a feature).
nlohmann::json locate(const CalibrationProblem& p, const CampaignResult& r);

// The runner of one stage's tasks for problem `p` ("baseline", "screen_<name>", "refit_<name>"): the
// caller gives each its own journal; every stage loads the baseline's packs (common random numbers).
using RunnerFactory = std::function<TaskRunner(const std::string& label, const CalibrationProblem& p)>;

Diagnosis diagnose(const CalibrationProblem& base, const std::vector<Candidate>& candidates, const DiagnosisSettings& s,
                   const RunnerFactory& runners, const std::function<void(const std::string&)>& log = {});

// The names in diagnosis.json that other commands read (report-index); "report" (the report's path,
// relative to diagnosis.json's folder) is the command line's.
namespace diagnosis_keys {
inline constexpr const char* verdict = "verdict";
inline constexpr const char* mechanism = "mechanism";
inline constexpr const char* misfit_before = "misfit_before";
inline constexpr const char* misfit_after = "misfit_after";
inline constexpr const char* report = "report";
}  // namespace diagnosis_keys

nlohmann::json to_json(const Diagnosis& d, const CalibrationProblem& base);

}  // namespace ballast::sim
