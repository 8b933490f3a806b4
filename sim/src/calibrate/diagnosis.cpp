#include "ballast/sim/calibrate/diagnosis.h"

#include <Eigen/Dense>
#include <boost/math/special_functions/gamma.hpp>
#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <sstream>

#include "ballast/sim/calibrate/statistics.h"
#include "ballast/sim/scenarios/hummel.h"
#include "ballast/sim/sim_error.h"

namespace ballast::sim {

std::vector<Candidate> hummel_candidates() {
  // Each: the mechanism's switch, its parameter's range and scale, and a moderate setting to screen.
  return {
      {"frame_compliance", "the press frame and platens deform in series with the sample (crosshead = plate + F / k)",
       {}, {"frame_stiffness_N_m", 2e6, 2e9, true}, 2e7, 2e9, ""},
      {"wall_friction", "rock-steel friction of the tube and plate distinct from rock-rock friction",
       {}, {"rock_steel_friction_deg", 2.0, 45.0, false}, 10.0, 0.0, "rock_friction_deg"},
      {"weibull_strength", "rock strengths scattered by a Weibull factor of median 1 around the seed's f0 / r_eq",
       {{"crush_criterion", "weibull-scatter"}}, {"weibull_m", 1.5, 30.0, true}, 3.0, 30.0, ""},
      {"size_effect", "strength scales as f0 / r_eq^alpha (the seed's law is alpha = 1)",
       {{"crush_criterion", "size-effect"}}, {"size_effect_alpha", 0.0, 2.5, false}, 1.6, 1.0, ""},
      {"contact_plasticity", "elasto-plastic normal contacts: unloading stiffer than loading, plastic overlap kept",
       {{"normal_law", "elastoplastic"}}, {"unloading_stiffness_ratio", 1.0, 20.0, true}, 4.0, 1.0, ""},
      {"rolling_resistance", "a rolling torque capped at mu_r r F_n at every contact",
       {{"rolling_law", "elastic-plastic"}}, {"rolling_friction", 0.005, 0.5, true}, 0.1, 0.005, ""},
      {"rate_dependence",
       "viscoelastic contacts (a standard linear solid on the overlap volume) relaxing with creep_time_s laboratory "
       "seconds: the slower the press, the softer the sample",
       {{"normal_law", "viscoelastic"}}, {"creep_fraction", 0.0, 0.9, false}, 0.4, 0.0, ""},
  };
}

CalibrationProblem with_candidate(const CalibrationProblem& base, const Candidate& c) {
  CalibrationProblem p = base;
  MechanismSettings& m = p.settings.mechanisms;
  for (const auto& [k, v] : c.choices) {
    if (k == "normal_law") m.normal_law = v;
    else if (k == "rolling_law") m.rolling_law = v;
    else if (k == "crush_criterion") m.crush_criterion = v;
    else throw InputError("candidate " + c.name + ": unknown mechanism choice " + k);
  }
  for (const auto& q : base.parameters)
    if (q.key == c.parameter.key) throw InputError("candidate " + c.name + ": its parameter " + q.key + " is already free");
  p.parameters.push_back(c.parameter);
  return p;
}

nlohmann::json locate(const CalibrationProblem& p, const CampaignResult& r) {
  nlohmann::json out;
  const auto features = p.features();
  // Several phases are tested at once: each at 0.05 / (number of phases) (Bonferroni), so that the
  // chance of any false alarm is at most 5 %.
  const double level = r.misfit.contains("by_phase") ? 0.05 / std::max<double>(1.0, double(r.misfit["by_phase"].size())) : 0.05;
  out["phase_level"] = level;
  if (r.misfit.contains("by_phase"))
    for (const auto& [phase, m] : r.misfit["by_phase"].items())
      out["phases"].push_back({{"phase", phase},
                               {"chi2", m["chi2"]},
                               {"dof", m["dof"]},
                               {"p_value", m["p_value"]},
                               {"significant", m["p_value"].get<double>() < level}});
  const auto& bp = r.points[r.best_point];
  const size_t n = features.size();
  for (size_t f = 0; f < n && bp.ok; ++f) {
    const double sd = std::sqrt(r.noise_covariance[f * n + f]);
    const double z = (r.recording_features[f] - bp.mean_features[f]) / sd;
    out["features"].push_back({{"name", features[f].name}, {"phase", features[f].phase}, {"z", z}, {"significant", std::abs(z) > 2.5}});
  }
  return out;
}

namespace {

// The base parameters' effect at the baseline's best fit, per unit of each parameter's unit interval:
// one run per seed with parameter j moved by kJacobianStep of its range (inwards at a bound), the
// difference of the seed means over the step (common random numbers). Also where each may move: the
// box [-u_j, 1 - u_j] around its best unit value u_j. A step whose run fails on some seed (a sample
// pulverised near a baseline that fits only at the edge of what the base model can do) is taken the
// other way when that stays within its range; a parameter with no step that runs is held at the baseline's value in the screening
// (its column zero, its box [0, 0]) and said so, rather than stopping the diagnosis.
constexpr double kJacobianStep = 0.1;

struct Nuisance {
  Eigen::MatrixXd jacobian;     // n features x p base parameters
  Eigen::VectorXd lo, hi;       // the box of the parameters' steps, in unit-interval units
  std::vector<Diagnosis::BaseStep> steps;  // per base parameter: the step taken, or why it is held
  // What every candidate's screening shares, computed once: the noise's Cholesky factor L (Σ = L Lᵀ),
  // the whitened residual L⁻¹r at the baseline's best fit and Jacobian L⁻¹J, and min over b of
  // |L⁻¹(r - J b)|² within the box.
  Eigen::MatrixXd L, white_jacobian;
  Eigen::VectorXd white_residual;
  double chi2_base_refitted = 0.0;
  Eigen::MatrixXd whiten(const Eigen::MatrixXd& m) const { return L.triangularView<Eigen::Lower>().solve(m); }
};

Nuisance base_jacobian(const CalibrationProblem& base, const CampaignResult& b, const TaskRunner& runner) {
  Nuisance nu;
  const PointRecord& bp = b.points[b.best_point];
  const size_t n = b.recording_features.size(), np = base.parameters.size(), seeds = base.seeds.size();
  nu.jacobian = Eigen::MatrixXd::Zero(static_cast<Eigen::Index>(n), static_cast<Eigen::Index>(np));
  nu.lo.resize(static_cast<Eigen::Index>(np));
  nu.hi.resize(static_cast<Eigen::Index>(np));
  nu.steps.resize(np);
  std::vector<double> u(np);
  for (size_t j = 0; j < np; ++j) {
    u[j] = std::clamp(base.parameters[j].unit(bp.values[j]), 0.0, 1.0);
    nu.steps[j].key = base.parameters[j].key;
  }
  // Runs the step h_j of each parameter in `which` on every seed; returns those whose runs failed on a seed.
  auto run_steps = [&](const std::vector<size_t>& which, const std::vector<double>& h) {
    std::vector<EvaluationTask> tasks;
    for (size_t j : which) {
      std::vector<double> values = bp.values;
      values[j] = base.parameters[j].value(u[j] + h[j]);
      for (auto seed : base.seeds) tasks.push_back({values, seed, false, {}});
    }
    std::vector<EvaluationResult> res;
    runner(tasks, res, [](size_t) {});
    std::vector<size_t> failed;
    for (size_t i = 0; i < which.size(); ++i) {
      const size_t j = which[i];
      std::string error;
      for (size_t k = 0; k < seeds && error.empty(); ++k)
        if (!res[i * seeds + k].ok) error = res[i * seeds + k].error;
      if (!error.empty()) {
        nu.steps[j].errors.push_back(error);
        failed.push_back(j);
        continue;
      }
      nu.steps[j].step_unit = h[j];
      for (size_t k = 0; k < seeds; ++k)
        for (size_t f = 0; f < n; ++f)
          nu.jacobian(static_cast<Eigen::Index>(f), static_cast<Eigen::Index>(j)) +=
              (res[i * seeds + k].features[f] - bp.mean_features[f]) / (double(seeds) * h[j]);
    }
    return failed;
  };
  std::vector<size_t> all(np);
  std::vector<double> h(np);
  for (size_t j = 0; j < np; ++j) all[j] = j, h[j] = u[j] + kJacobianStep <= 1.0 ? kJacobianStep : -kJacobianStep;
  std::vector<size_t> retry;
  for (size_t j : run_steps(all, h))
    if (u[j] - h[j] >= 0.0 && u[j] - h[j] <= 1.0) retry.push_back(j), h[j] = -h[j];
    else nu.steps[j].held = true;
  if (!retry.empty())
    for (size_t j : run_steps(retry, h)) nu.steps[j].held = true;
  for (size_t j = 0; j < np; ++j) {
    const bool held = nu.steps[j].held;
    nu.lo[static_cast<Eigen::Index>(j)] = held ? 0.0 : -u[j];
    nu.hi[static_cast<Eigen::Index>(j)] = held ? 0.0 : 1.0 - u[j];
  }
  Eigen::VectorXd r(static_cast<Eigen::Index>(n));
  for (size_t f = 0; f < n; ++f) r[static_cast<Eigen::Index>(f)] = b.recording_features[f] - bp.mean_features[f];
  const Eigen::Map<const Eigen::MatrixXd> sigma(b.noise_covariance.data(), static_cast<Eigen::Index>(n), static_cast<Eigen::Index>(n));
  nu.L = Eigen::LLT<Eigen::MatrixXd>(sigma).matrixL();
  nu.white_residual = nu.whiten(r);
  nu.white_jacobian = nu.whiten(nu.jacobian);
  Eigen::VectorXd shift;
  nu.chi2_base_refitted = stats::box_least_squares(nu.white_jacobian, nu.white_residual, nu.lo, nu.hi, shift);
  return nu;
}

// The candidate's null setting at a point of the base parameters: null_value, or the base parameter
// null_same_as there (free) or as fixed (InputError for an unknown key).
double null_at(const CalibrationProblem& base, const Candidate& c, const std::vector<double>& values) {
  if (c.null_same_as.empty()) return c.null_value;
  const auto it = std::find_if(base.parameters.begin(), base.parameters.end(), [&](const FreeParameter& q) { return q.key == c.null_same_as; });
  HummelSettings fixed = base.settings;
  return it != base.parameters.end() ? values[static_cast<size_t>(it - base.parameters.begin())] : hummel_schema(fixed).get(c.null_same_as);
}

// The screening of one candidate: Δ = its features' seed mean minus the baseline's at the baseline's
// best fit. Its score is the drop of χ² that a step a·Δ (a in [0, 3]) gives when the base parameters
// may move too, in the linear model r ≈ J b + a Δ (J: base_jacobian, b within the parameters' box):
// min over b of χ²(r - J b) minus min over (a, b) of χ²(r - J b - a Δ). Without b a mechanism whose
// effect the base parameters have absorbed (a stiffer press frame looks like a softer sample) scores
// low at the baseline, which had moved to absorb it; with b, only the part of Δ the base parameters
// cannot make counts, and it counts fully. The fixed-base score (b = 0) is kept for comparison.
// A screening run that fails at the moderate setting is no evidence against the candidate: a baseline
// fitted at the edge of what its model can run (samples about to pulverise) fails at almost any push.
// The setting is then moved halfway to the mechanism's null (in its parameter's scale) and run again,
// up to kScreenRetries times; the step a is then allowed as far as from the first setting (3 · 2^k).
constexpr int kScreenRetries = 2;

ScreenResult screen(const CalibrationProblem& base, const CampaignResult& b, const Candidate& c, const Nuisance& nu,
                    const TaskRunner& runner) {
  ScreenResult s;
  s.candidate = c;
  const PointRecord& bp = b.points[b.best_point];
  const double null_value = null_at(base, c, bp.values);
  const size_t n = b.recording_features.size();
  Eigen::VectorXd d;
  std::vector<Eigen::VectorXd> per_seed;  // Δ on each seed (against the baseline's run on that seed)
  double setting = c.screen_value, reach = 3.0;
  for (int attempt = 0;; ++attempt) {
    std::vector<double> values = bp.values;
    values.push_back(setting);
    std::vector<EvaluationTask> tasks;
    for (auto seed : base.seeds) tasks.push_back({values, seed, false, {}});
    std::vector<EvaluationResult> res;
    runner(tasks, res, [](size_t) {});
    d = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(n));
    std::string error;
    for (const auto& x : res) {
      if (!x.ok) {
        error = x.error;
        break;
      }
      for (size_t f = 0; f < n; ++f) d[f] += x.features[f] / double(res.size());
    }
    if (error.empty()) {
      per_seed.clear();
      for (size_t i = 0; i < res.size(); ++i)
        for (size_t k = 0; k < bp.seeds.size(); ++k)
          if (bp.seeds[k] == tasks[i].seed && bp.runs[k].ok && bp.runs[k].features.size() == n) {
            Eigen::VectorXd e(static_cast<Eigen::Index>(n));
            for (size_t f = 0; f < n; ++f) e[static_cast<Eigen::Index>(f)] = res[i].features[f] - bp.runs[k].features[f];
            per_seed.push_back(e);
          }
      break;
    }
    s.failed_settings.push_back(setting);
    s.error = error;
    const double weaker = c.parameter.log_scale ? std::sqrt(setting * null_value) : 0.5 * (setting + null_value);
    if (attempt == kScreenRetries || weaker == setting) return s;  // (a setting at its null: nothing weaker to run)
    setting = weaker;
    reach *= 2.0;
  }
  s.screened_at = setting;
  s.error.clear();
  for (size_t f = 0; f < n; ++f) d[f] -= bp.mean_features[f];
  const Eigen::VectorXd& wr = nu.white_residual;
  const Eigen::VectorXd wd = nu.whiten(d);
  // Fixed base: the best a alone.
  {
    const double dd = wd.squaredNorm(), dr = wd.dot(wr);
    const double a = dd > 0 ? std::clamp(dr / dd, 0.0, reach) : 0.0;
    s.chi2_drop_fixed_base = wr.squaredNorm() - (wr - a * wd).squaredNorm();
    s.step_fixed_base = a;
  }
  const Eigen::Index np = nu.jacobian.cols();
  Eigen::VectorXd x1;
  Eigen::MatrixXd A(static_cast<Eigen::Index>(n), np + 1);
  A << nu.white_jacobian, wd;
  Eigen::VectorXd lo(np + 1), hi(np + 1);
  lo << nu.lo, 0.0;
  hi << nu.hi, reach;
  const double with = stats::box_least_squares(A, wr, lo, hi, x1);
  s.chi2_drop = std::max(0.0, nu.chi2_base_refitted - with);
  // Its visibility: what the base parameters, within their box, leave of the effect itself; and how
  // much of that the runs' chaos would give by itself: the spread of Δ between seeds, outside the
  // span of the base parameters' effects, as the error of its seed mean (unbiased for two seeds or more).
  {
    Eigen::VectorXd xb;
    s.effect_chi2 = wd.squaredNorm();
    s.distinct_chi2 = np > 0 ? std::min(s.effect_chi2, stats::box_least_squares(nu.white_jacobian, wd, nu.lo, nu.hi, xb)) : s.effect_chi2;
    const size_t m = per_seed.size();
    if (m >= 2) {
      // An orthonormal basis of the base parameters' effects (a held parameter's column is zero: left out).
      std::vector<Eigen::Index> cols;
      for (Eigen::Index j = 0; j < np; ++j)
        if (nu.white_jacobian.col(j).squaredNorm() > 0.0) cols.push_back(j);
      Eigen::MatrixXd J(static_cast<Eigen::Index>(n), static_cast<Eigen::Index>(cols.size()));
      for (size_t j = 0; j < cols.size(); ++j) J.col(static_cast<Eigen::Index>(j)) = nu.white_jacobian.col(cols[j]);
      const Eigen::MatrixXd Q = J.cols() > 0 ? Eigen::MatrixXd(J.householderQr().householderQ() *
                                                               Eigen::MatrixXd::Identity(static_cast<Eigen::Index>(n), J.cols()))
                                             : Eigen::MatrixXd(static_cast<Eigen::Index>(n), 0);
      Eigen::VectorXd mean = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(n));
      for (const auto& e : per_seed) mean += e / double(m);
      double ss = 0.0;
      for (const auto& e : per_seed) {
        const Eigen::VectorXd w = nu.whiten(e - mean);
        ss += (w - Q * (Q.transpose() * w)).squaredNorm();
      }
      s.distinct_chaos_chi2 = std::min(s.distinct_chi2, ss / double(m * (m - 1)));
    }
  }
  s.step = x1[np];
  s.base_shift.assign(x1.data(), x1.data() + np);
  s.delta.assign(d.data(), d.data() + n);
  s.ok = true;
  return s;
}

bool any_phase_significant(const nlohmann::json& located) {
  if (located.contains("phases"))
    for (const auto& ph : located["phases"])
      if (ph["significant"].get<bool>()) return true;
  return false;
}

double chi2_of(const CampaignResult& r) {
  return r.misfit.contains("total") ? r.misfit["total"]["chi2"].get<double>() : std::nan("");
}
double chi2_per_dof_of(const CampaignResult& r) {
  return r.misfit.contains("total") ? r.misfit["total"]["chi2_per_dof"].get<double>() : std::nan("");
}
// The total misfit's p-value (0 without a misfit: nothing ran).
double p_value_of(const CampaignResult& r) {
  return r.misfit.contains("total") ? r.misfit["total"]["p_value"].get<double>() : 0.0;
}
// A model fits within the noise: total p >= 0.05 and no phase significant (`located`: locate()'s).
bool fits_within_noise(const CampaignResult& r, const nlohmann::json& located) {
  return p_value_of(r) >= 0.05 && !any_phase_significant(located);
}

}  // namespace

HeldOut held_out_checks(const CalibrationProblem& base, const CampaignResult& baseline, const std::string& model,
                        const CalibrationProblem& p, const CampaignResult& r, const TaskRunner& runner) {
  HeldOut h;
  h.model = model;
  // Each feature's recording and phase (the same for base and p: a candidate adds no feature).
  const std::vector<Feature> features = base.features();
  std::vector<size_t> recording_of;
  for (size_t k = 0; k < base.recordings.size(); ++k)
    recording_of.insert(recording_of.end(), base.recordings[k].features.size(), k);
  const size_t n = features.size();
  struct Part {
    std::string kind, name;
    std::vector<bool> fit, held;
  };
  std::vector<Part> parts;
  const std::vector<double> peaks = base.peaks_N();
  if (peaks.size() >= 2)
    for (double peak : peaks) {
      Part q{"peak", "peak_" + std::to_string(static_cast<long long>(std::llround(peak))) + "N", std::vector<bool>(n), std::vector<bool>(n)};
      for (size_t f = 0; f < n; ++f) {
        const bool mine = base.recordings[recording_of[f]].peak_force_N == peak;
        q.fit[f] = mine;
        q.held[f] = !mine;
      }
      parts.push_back(q);
    }
  auto loading = [](const std::string& phase) { return phase.rfind("loading", 0) == 0 || phase == "peak"; };
  auto unloading = [](const std::string& phase) { return phase == "unloading" || phase == "permanent"; };
  {
    Part l{"branch", "loading", std::vector<bool>(n), std::vector<bool>(n)}, u{"branch", "unloading", std::vector<bool>(n), std::vector<bool>(n)};
    for (size_t f = 0; f < n; ++f) {
      l.fit[f] = u.held[f] = loading(features[f].phase);
      l.held[f] = u.fit[f] = unloading(features[f].phase);
    }
    parts.push_back(l);
    parts.push_back(u);
  }
  // The parts' fits, then one batch of real runs: every part's fit on every seed.
  std::vector<EvaluationTask> tasks;
  for (const Part& q : parts) {
    PartCheck c;
    c.kind = q.kind;
    c.part = q.name;
    c.features_fit = static_cast<size_t>(std::count(q.fit.begin(), q.fit.end(), true));
    c.features_held_out = static_cast<size_t>(std::count(q.held.begin(), q.held.end(), true));
    try {
      c.fit = fit_part(p, r, q.fit);
      c.ok = true;
      for (auto seed : p.seeds) tasks.push_back({c.fit.best, seed, false, {}});
    } catch (const std::exception& e) {
      c.error = e.what();
    }
    h.parts.push_back(c);
  }
  std::vector<EvaluationResult> res;
  if (!tasks.empty()) runner(tasks, res, [](size_t) {});
  size_t t = 0;
  for (size_t k = 0; k < parts.size(); ++k) {
    PartCheck& c = h.parts[k];
    if (!c.ok) continue;
    std::vector<double> mean(n, 0.0);
    for (size_t s = 0; s < p.seeds.size(); ++s, ++t) {
      if (!res[t].ok) {
        c.ok = false;
        c.error = res[t].error;
        continue;
      }
      for (size_t f = 0; f < n; ++f) mean[f] += res[t].features[f] / double(p.seeds.size());
    }
    if (!c.ok) continue;
    c.chi2_fit = chi2_under(base, baseline, mean, parts[k].fit);
    c.chi2_held_out = chi2_under(base, baseline, mean, parts[k].held);
    (c.kind == "peak" ? h.chi2_peaks : h.chi2_branches) += c.chi2_held_out;
    (c.kind == "peak" ? h.features_peaks : h.features_branches) += c.features_held_out;
  }
  // Disagreement: a base parameter's 95 % intervals disjoint between two parts of one kind.
  for (const std::string kind : {"peak", "branch"})
    for (size_t a = 0; a < h.parts.size(); ++a)
      for (size_t b = a + 1; b < h.parts.size(); ++b) {
        const PartCheck &x = h.parts[a], &y = h.parts[b];
        if (x.kind != kind || y.kind != kind || !x.ok || !y.ok) continue;
        for (size_t j = 0; j < base.parameters.size(); ++j) {
          const ParameterEstimate &px = x.fit.parameters[j], &py = y.fit.parameters[j];
          if (px.hi95 < py.lo95 || py.hi95 < px.lo95)
            h.disagreements.push_back(px.key + ": " + x.part + " " + std::to_string(px.best) + " [" + std::to_string(px.lo95) + ", " +
                                      std::to_string(px.hi95) + "] vs " + y.part + " " + std::to_string(py.best) + " [" +
                                      std::to_string(py.lo95) + ", " + std::to_string(py.hi95) + "]");
        }
      }
  return h;
}

std::vector<CurveBand> curve_bands(const CalibrationProblem& p, const std::string& model, const std::vector<double>& values,
                                   const TaskRunner& runner) {
  std::vector<std::uint64_t> seeds = p.seeds;
  seeds.insert(seeds.end(), p.scatter_seeds.begin(), p.scatter_seeds.end());
  std::vector<EvaluationTask> tasks;
  for (auto seed : seeds) tasks.push_back({values, seed, true, {}});
  std::vector<EvaluationResult> res;
  runner(tasks, res, [](size_t) {});
  constexpr int kLevels = 40;
  std::vector<CurveBand> out;
  for (double peak : p.peaks_N()) {
    CurveBand b;
    b.model = model;
    b.peak_N = peak;
    const double seat_F = p.spec.seating_fraction * peak;
    for (int i = 0; i < kLevels; ++i) {
      b.load_force_N.push_back(seat_F + (peak - seat_F) * i / (kLevels - 1.0));
      b.unload_force_N.push_back(peak - (peak - seat_F) * i / (kLevels - 1.0));
    }
    // Per pack: the travel from seating at each level (NaN where the branch does not reach it).
    std::vector<std::vector<double>> load, unload;
    for (const auto& r : res) {
      if (!r.ok) continue;
      for (const auto& c : r.curves) {
        if (c.peak_target_N != peak) continue;
        std::vector<CurvePoint> pts;
        for (size_t i = 0; i < c.travel_m.size(); ++i) pts.push_back({c.travel_m[i], c.force_N[i], c.unloading[i]});
        const double seat = loading_reach(pts, seat_F);
        if (!std::isfinite(seat)) continue;
        std::vector<double> l, u;
        for (int i = 0; i < kLevels; ++i) {
          l.push_back(loading_reach(pts, b.load_force_N[static_cast<size_t>(i)]) - seat);
          u.push_back(unloading_reach(pts, b.unload_force_N[static_cast<size_t>(i)]) - seat);
        }
        load.push_back(l);
        unload.push_back(u);
      }
    }
    b.packs = static_cast<int>(load.size());
    auto stats_of = [&](const std::vector<std::vector<double>>& x, std::vector<double>& mean, std::vector<double>& sd) {
      for (int i = 0; i < kLevels; ++i) {
        double s1 = 0, s2 = 0;
        int k = 0;
        for (const auto& v : x)
          if (std::isfinite(v[static_cast<size_t>(i)])) s1 += v[static_cast<size_t>(i)], s2 += v[static_cast<size_t>(i)] * v[static_cast<size_t>(i)], ++k;
        const double m = k ? s1 / k : std::nan("");
        mean.push_back(m);
        sd.push_back(k > 1 ? std::sqrt(std::max(0.0, (s2 - k * m * m) / (k - 1))) : std::nan(""));
      }
    };
    stats_of(load, b.load_mean_m, b.load_sd_m);
    stats_of(unload, b.unload_mean_m, b.unload_sd_m);
    out.push_back(b);
  }
  return out;
}

PriorRuns baseline_as_prior(const CalibrationProblem& base, const CampaignResult& baseline, const Candidate& c,
                            const DiagnosisSettings& s, CalibrationProblem& p) {
  PriorRuns prior;
  prior.from = "the baseline";
  for (size_t k = 0; k < baseline.points.size(); ++k) {
    PointRecord pt = baseline.points[k];
    const double v = null_at(base, c, pt.values);
    if (!(v >= c.parameter.min && v <= c.parameter.max)) continue;  // the mechanism cannot be off within its range there
    pt.values.push_back(v);
    // The baseline's best fit with the mechanism off is the refit's warm start (a diagnosis scores
    // the better of it and the refit's best fit).
    pt.stage = k == baseline.best_point ? "start" : "baseline " + pt.stage;
    prior.points.push_back(std::move(pt));
  }
  // The scatter between packs C, measured at the baseline's scatter point (the campaign adds the
  // sensors' and the seed mean's parts to it again).
  prior.scatter_cov = baseline.scatter_cov;
  prior.shrinkage = baseline.shrinkage;
  prior.scatter_packs = baseline.scatter_packs;
  // The design: the base parameters over the box the baseline's posterior was trusted in, the
  // candidate's parameter over its whole range.
  const size_t np = p.parameters.size();
  prior.design_lo.assign(np, 0.0);
  prior.design_hi.assign(np, 1.0);
  if (baseline.posterior.contains("trusted_box"))
    for (size_t j = 0; j + 1 < np; ++j) {
      const FreeParameter& q = p.parameters[j];
      const auto& b = baseline.posterior["trusted_box"].at(q.key);
      prior.design_lo[j] = std::clamp(q.unit(b.at(0).get<double>()), 0.0, 1.0);
      prior.design_hi[j] = std::clamp(q.unit(b.at(1).get<double>()), 0.0, 1.0);
    }
  const int n = static_cast<int>(np);
  if (p.design_points == 0) p.design_points = s.refit_design > 0 ? s.refit_design : 2 * n;
  if (p.zoom_points == 0) p.zoom_points = s.refit_zoom > 0 ? s.refit_zoom : 2 * n;
  if (p.posterior_points == 0) p.posterior_points = s.refit_posterior > 0 ? s.refit_posterior : n + 2;
  return prior;
}

Diagnosis diagnose(const CalibrationProblem& base, const std::vector<Candidate>& candidates, const DiagnosisSettings& s,
                   const RunnerFactory& runners, const std::function<void(const std::string&)>& log) {
  auto say = [&](const std::string& m) {
    if (log) log(m);
  };
  Diagnosis d;
  d.refits_from_baseline = s.refit_from_baseline;
  say("baseline calibration");
  d.baseline = run_campaign(base, runners("baseline", base));
  d.misfit_before = chi2_per_dof_of(d.baseline);
  d.located = locate(base, d.baseline);
  // A baseline whose posterior, as the response surface extrapolates it, lies mostly where the base
  // model's runs fail, or whose posterior's mode could not be run, fits only at the edge of what the
  // base model can do (the recordings pull it to where its samples fail): a sign of missing physics.
  if (!d.baseline.mode_failure.empty() || d.baseline.infeasible_mass >= 0.5) {
    std::ostringstream m;
    m.precision(2);
    m << "the baseline fits only at the edge of what the base model can run (a sign of missing physics): " << 100 * d.baseline.infeasible_mass
      << " % of its posterior's mass, as the response surface extrapolates it, lies where its runs fail";
    if (!d.baseline.mode_failure.empty())
      m << "; its posterior's mode could not be run (" << d.baseline.mode_failure << "), so its best fit is the run point of lowest chi2";
    d.notes.push_back(m.str());
  }

  std::vector<size_t> order;
  say("the base parameters' effect at the baseline's best fit");
  if (const PointRecord& bb = d.baseline.points[d.baseline.best_point]; !bb.ok)
    throw SimError("diagnose: the baseline's best fit could not be run (" + bb.first_error() +
                   ") and no other point of the baseline ran: nothing to screen from");
  const Nuisance nu = base_jacobian(base, d.baseline, runners("screen_base", base));
  d.base_steps = nu.steps;
  for (const auto& st : nu.steps)
    if (st.held)
      d.notes.push_back("the base parameter " + st.key + " is held at the baseline's best fit in the screening: its step of " +
                        std::to_string(static_cast<int>(std::lround(100 * kJacobianStep))) + " % of its range failed " +
                        (st.errors.size() > 1 ? "both ways" : "the only way within its range") + " (" + st.errors.back() + ")");
  for (size_t i = 0; i < candidates.size(); ++i) {
    say("screening " + candidates[i].name);
    const CalibrationProblem p = with_candidate(base, candidates[i]);
    d.screening.push_back(screen(base, d.baseline, candidates[i], nu, runners("screen_" + candidates[i].name, p)));
  }
  // Refitted: the candidates whose score passes the threshold; and when the baseline misses (in total or
  // in a phase), those above a low floor too (best first), since the linear score understates
  // a mechanism whose effect the base parameters absorbed by moving far (the refit, with real runs,
  // decides).
  const bool baseline_misses = !fits_within_noise(d.baseline, d.located);
  for (size_t i = 0; i < candidates.size(); ++i) {
    const ScreenResult& sr = d.screening[i];
    if (sr.ok && (sr.chi2_drop > s.screen_threshold || (baseline_misses && sr.chi2_drop > s.screen_floor))) order.push_back(i);
  }
  std::sort(order.begin(), order.end(), [&](size_t a, size_t b) { return d.screening[a].chi2_drop > d.screening[b].chi2_drop; });
  if (order.size() > static_cast<size_t>(s.refits)) order.resize(static_cast<size_t>(s.refits));

  const PointRecord& bbest = d.baseline.points[d.baseline.best_point];
  const double chi_base = bbest.ok ? chi2_under(base, d.baseline, bbest.mean_features) : chi2_of(d.baseline);
  double best_drop = 0.0;
  std::optional<size_t> answer;  // its index in d.refits
  for (size_t n = 0; n < order.size(); ++n) {
    const Candidate& c = candidates[order[n]];
    say("refit with " + c.name);
    CalibrationProblem p = with_candidate(base, c);
    if (s.refit_from_baseline) {
      const PriorRuns prior = baseline_as_prior(base, d.baseline, c, s, p);
      d.refits.emplace_back(c, run_campaign(p, runners("refit_" + c.name, p), {}, &prior));
    } else {
      // The warm start: the baseline's best fit with the mechanism off (as near as its range allows).
      std::vector<double> start = bbest.values;
      start.push_back(std::clamp(null_at(base, c, bbest.values), c.parameter.min, c.parameter.max));
      p.start_points = {start};
      d.refits.emplace_back(c, run_campaign(p, runners("refit_" + c.name, p)));
    }
    const CampaignResult& r = d.refits.back().second;
    Diagnosis::RefitScore score;
    score.chi2 = std::numeric_limits<double>::infinity();
    for (size_t k = 0; k < r.points.size(); ++k) {
      const PointRecord& pt = r.points[k];
      if (!pt.ok || (k != r.best_point && pt.stage != "start")) continue;
      const double chi = chi2_under(base, d.baseline, pt.mean_features);
      if (chi < score.chi2) score.chi2 = chi, score.from = k == r.best_point ? "best" : "start";
    }
    score.drop = chi_base - score.chi2;
    d.refit_scores.push_back(score);
    const double drop = score.drop;
    // A mechanism whose parameter the data leave undetermined (its 95 % interval over most of its
    // range) is not named, however much it lowers chi2: the fit does not say how strong it is, and a
    // parameter free over its whole range can soak up noise.
    const bool determined = !r.parameters.empty() && r.parameters.back().determined;
    if (drop > s.significance_drop && !determined) {
      std::ostringstream m;
      m.precision(3);
      m << c.name << " lowers chi2 by " << drop << " but leaves " << c.parameter.key
        << " undetermined (95 % interval over most of its range): not named";
      d.notes.push_back(m.str());
    }
    if (drop > s.significance_drop && determined && drop > best_drop) {
      best_drop = drop;
      d.mechanism = c.name;
      answer = d.refits.size() - 1;
      if (s.stop_when_fitted && n + 1 < order.size() && fits_within_noise(r, locate(p, r))) {
        std::ostringstream m;
        m.precision(3);
        m << c.name << "'s refit fits within the noise (p = " << p_value_of(r) << ", no phase significant), so the refits stopped:";
        for (size_t k = n + 1; k < order.size(); ++k)
          m << (k == n + 1 ? " " : ", ") << candidates[order[k]].name << " (screening score " << d.screening[order[k]].chi2_drop << ")";
        m << " not refitted: below this refit's chi2 (" << score.chi2 << " under the baseline's noise) it could lower chi2 by at most that much"
          << " (--every-refit refits it)";
        d.notes.push_back(m.str());
        for (size_t k = n + 1; k < order.size(); ++k) d.not_refitted.push_back(candidates[order[k]].name);
        break;
      }
    }
  }
  // What the report shows of the baseline and the answer: the held-out checks and the seed bands.
  say("held-out checks and seed bands of the baseline");
  d.held_out_baseline = held_out_checks(base, d.baseline, "baseline", base, d.baseline, runners("heldout_baseline", base));
  for (const auto& x : d.held_out_baseline.disagreements)
    d.notes.push_back("the baseline's parameters disagree between parts of the data (a sign of missing physics): " + x);
  d.bands = curve_bands(base, "baseline", bbest.values, runners("band_baseline", base));
  if (answer) {
    const auto& [c, r] = d.refits[*answer];
    const CalibrationProblem p = with_candidate(base, c);
    say("held-out checks and seed bands of " + c.name);
    d.held_out_answer = held_out_checks(base, d.baseline, c.name, p, r, runners("heldout_" + c.name, p));
    for (auto& b : curve_bands(p, c.name, r.points[r.best_point].values, runners("band_" + c.name, p))) d.bands.push_back(b);
  }
  {
    // The candidates these recordings cannot show at their screening setting: what a "none" cannot rule
    // out. One whose screening score passed the threshold is left out: the recordings showed it
    // (stronger than its setting).
    std::ostringstream list;
    list.precision(2);
    int hidden = 0;
    for (const auto& sr : d.screening)
      if (sr.ok && sr.distinct_chi2 - sr.distinct_chaos_chi2 < s.screen_threshold && !(sr.chi2_drop > s.screen_threshold)) {
        list << (hidden++ ? ", " : " ") << sr.candidate.name << " at " << sr.candidate.parameter.key << " = " << sr.screened_at << " ("
             << sr.distinct_chi2 << " of its " << sr.effect_chi2;
        if (sr.distinct_chaos_chi2 > 0) list << ", of which the runs' chaos " << sr.distinct_chaos_chi2;
        list << ")";
      }
    if (hidden) {
      std::ostringstream m;
      m.precision(3);
      m << "hidden by the base parameters at their screening setting (the chi2 a mechanism of that strength alone would leave once "
           "the base parameters absorbed what they can, of the chi2 it moves the curve by; less the share the runs' own chaos "
           "gives, it is under the screening threshold "
        << s.screen_threshold << "):" << list.str()
        << "; these recordings cannot tell a mechanism of that strength from the base model (a stronger one they may)";
      d.notes.push_back(m.str());
    }
  }
  if (answer) {
    d.verdict = "mechanism";
    // After: the answer's own misfit, under the noise measured at its best fit (as the baseline's
    // misfit is under the noise at the baseline's): the goodness of fit of each model. Under the
    // baseline's noise too (the likelihood ratio's terms).
    const CampaignResult& r = d.refits[*answer].second;
    d.misfit_after = chi2_per_dof_of(r);
    const double chi_after = d.refit_scores[*answer].chi2;
    const double dof_after = d.baseline.misfit["total"]["dof"].get<double>() - 1.0;
    d.misfit_after_baseline_noise = chi_after / std::max(1.0, dof_after);
    const double p_after = p_value_of(r);
    if (p_after < 0.05) d.notes.push_back(d.mechanism + " explains part of the misfit; a significant misfit remains (p = " + std::to_string(p_after) + ")");
  } else if (fits_within_noise(d.baseline, d.located)) {
    d.verdict = "none";
    d.misfit_after = d.misfit_after_baseline_noise = d.misfit_before;
  } else {
    d.verdict = "unexplained";
    d.misfit_after = d.misfit_after_baseline_noise = d.misfit_before;
    std::string where;
    if (d.located.contains("phases"))
      for (const auto& ph : d.located["phases"])
        if (ph["significant"].get<bool>()) where += (where.empty() ? "" : ", ") + ph["phase"].get<std::string>();
    d.notes.push_back("a significant misfit no candidate removes" + (where.empty() ? std::string(" (in total)") : " in: " + where));
  }
  return d;
}

nlohmann::json to_json(const Diagnosis& d, const CalibrationProblem& base) {
  nlohmann::json j;
  j[diagnosis_keys::verdict] = d.verdict;
  j[diagnosis_keys::mechanism] = d.mechanism.empty() ? nlohmann::json(nullptr) : nlohmann::json(d.mechanism);
  j[diagnosis_keys::misfit_before] = d.misfit_before;
  j[diagnosis_keys::misfit_after] = d.misfit_after;
  j["misfit_after_under_baseline_noise"] = d.misfit_after_baseline_noise;
  j["misfit_note"] =
      "chi2/dof of each model at its best fit under the noise measured there (scatter between packs at that point, the "
      "seed mean's error, the sensors'); misfit_after_under_baseline_noise: the answer's under the baseline's noise";
  j["located"] = d.located;
  j["notes"] = d.notes;
  for (const auto& st : d.base_steps)
    j["base_effect"].push_back({{"key", st.key}, {"step_unit", st.step_unit}, {"held", st.held}, {"errors", st.errors}});
  for (const auto& s : d.screening) {
    const Candidate& c = s.candidate;
    nlohmann::json e = {{"candidate", c.name},          {"ok", s.ok},
                        {"chi2_drop_linear", s.chi2_drop}, {"step", s.step},
                        {"base_shift_unit", s.base_shift},
                        {"chi2_drop_fixed_base", s.chi2_drop_fixed_base}, {"step_fixed_base", s.step_fixed_base},
                        {"effect_chi2", s.effect_chi2}, {"distinct_chi2", s.distinct_chi2},
                        {"distinct_chaos_chi2", s.distinct_chaos_chi2},
                        {"physics", c.physics},          {"parameter", c.parameter.key},
                        {"screen_value", c.screen_value}};
    if (s.ok) e["screened_at"] = s.screened_at;
    if (!s.failed_settings.empty()) e["failed_settings"] = s.failed_settings;
    if (!s.error.empty()) e["error"] = s.error;
    j["screening"].push_back(e);
  }
  for (size_t k = 0; k < d.refits.size(); ++k) {
    const auto& [c, r] = d.refits[k];
    const std::string& name = c.name;
    nlohmann::json e = {{"candidate", name}, {"misfit", r.misfit}};
    for (const auto& p : r.parameters) e["parameters"].push_back({{"key", p.key}, {"best", p.best}, {"lo95", p.lo95}, {"hi95", p.hi95}, {"determined", p.determined}});
    e["chi2_drop"] = d.refit_scores[k].drop;
    e["chi2_under_baseline_noise"] = d.refit_scores[k].chi2;
    e["chi2_from"] = d.refit_scores[k].from;
    e["null_value"] = c.null_same_as.empty() ? nlohmann::json(c.null_value) : nlohmann::json(c.null_same_as);
    size_t runs = 0;  // its own (a refit continuing the baseline took over the baseline's points, its start among them)
    for (size_t k = r.taken_over; k < r.points.size(); ++k) runs += r.points[k].runs.size();
    e["runs"] = runs;
    j["refits"].push_back(e);
    if (name == d.mechanism) j["answer"] = e;
  }
  j["not_refitted"] = d.not_refitted;
  j["refits_from"] = d.refits_from_baseline
                        ? "the baseline: its points (the mechanism at its null setting) in the response surface, its scatter "
                          "between packs as the noise, a smaller design over the box its posterior was trusted in"
                        : "scratch: each refit a calibration of its own (the whole box, its own scatter packs)";
  j["rule"] =
      "screen every candidate at the baseline's best fit (common seeds), its score the linear chi2 drop of a step "
      "along its effect with the base parameters free to move too; refit those whose score exceeds 2.71 (or 0.5 when "
      "the baseline misses significantly), at most --refits, best first, each starting at the baseline's best fit with the "
      "mechanism off; a refit whose chi2 (under the baseline's noise, at the better of its best fit and its start) is "
      "lower than the baseline's by more than 2.71 (5 % point of the 50:50 "
      "mixture of chi2_0 and chi2_1, the null putting the extra parameter on its bound) names the mechanism if the "
      "data determine its parameter (95 % interval inside 80 % of its range), the largest drop winning, and the refits "
      "stop once one names its mechanism and fits within the noise (unless --every-refit); otherwise "
      "'none' when the baseline fits (total p >= 0.05 and no phase below 0.05 / phases), else 'unexplained'";
  auto held_json = [](const HeldOut& h) {
    nlohmann::json e = {{"model", h.model},
                        {"chi2_held_out_peaks", h.chi2_peaks},
                        {"features_held_out_peaks", h.features_peaks},
                        {"chi2_held_out_branches", h.chi2_branches},
                        {"features_held_out_branches", h.features_branches},
                        {"disagreements", h.disagreements},
                        {"parts", nlohmann::json::array()}};
    for (const auto& c : h.parts) {
      nlohmann::json x = {{"kind", c.kind}, {"part", c.part}, {"ok", c.ok}, {"chi2_fit", c.chi2_fit}, {"features_fit", c.features_fit},
                          {"chi2_held_out", c.chi2_held_out}, {"features_held_out", c.features_held_out}, {"notices", c.fit.notices}};
      if (!c.ok) x["error"] = c.error;
      for (const auto& p : c.fit.parameters) x["parameters"].push_back({{"key", p.key}, {"best", p.best}, {"lo95", p.lo95}, {"hi95", p.hi95}});
      e["parts"].push_back(x);
    }
    return e;
  };
  j["held_out"] = {{"baseline", held_json(d.held_out_baseline)}};
  if (!d.held_out_answer.model.empty()) j["held_out"]["answer"] = held_json(d.held_out_answer);
  j["held_out"]["note"] =
      "each peak load's recordings (when there are two or more) and each branch (loading: loading phases and peak; unloading: "
      "unloading and permanent) calibrated alone from the model's runs (response surface, no new run), the fit run on the "
      "calibration's seeds, and the rest of the data predicted: chi2 of the held-out features under the baseline's noise";
  for (const auto& b : d.bands) {
    auto mm = [](const std::vector<double>& v) {
      std::vector<double> o;
      for (double x : v) o.push_back(1e3 * x);
      return o;
    };
    j["bands"].push_back({{"model", b.model},
                          {"peak_N", b.peak_N},
                          {"packs", b.packs},
                          {"loading", {{"force_N", b.load_force_N}, {"travel_mean_mm", mm(b.load_mean_m)}, {"travel_sd_mm", mm(b.load_sd_m)}}},
                          {"unloading", {{"force_N", b.unload_force_N}, {"travel_mean_mm", mm(b.unload_mean_m)}, {"travel_sd_mm", mm(b.unload_sd_m)}}}});
  }
  j["bands_note"] =
      "the best fit of the baseline and of the answer run on every packing seed of the calibration (seeds and scatter seeds): "
      "crosshead travel from the seating point (mm) at each force level, mean and sd between packs, per peak and branch";
  j["baseline_parameters"] = nlohmann::json::array();
  for (const auto& p : d.baseline.parameters) j["baseline_parameters"].push_back({{"key", p.key}, {"best", p.best}, {"lo95", p.lo95}, {"hi95", p.hi95}});
  j["fingerprint"] = base.fingerprint();
  return j;
}

}  // namespace ballast::sim
