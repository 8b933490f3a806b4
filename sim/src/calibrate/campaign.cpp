#include "ballast/sim/calibrate/campaign.h"

#include <algorithm>
#include <sstream>
#include <boost/math/special_functions/gamma.hpp>
#include <chrono>
#include <cmath>
#include <optional>
#include <limits>
#include <map>
#include <nlopt.hpp>

#include "ballast/sim/calibrate/statistics.h"
#include "ballast/sim/sim_error.h"

namespace ballast::sim {
namespace {

using stats::Box;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
// Floors of a feature's noise: a travel is not known better than 10 µm, a % passing better than 0.1.
constexpr double kTravelFloor_m = 1e-5, kPsdFloor_percent = 0.1;
constexpr size_t kPosteriorSamples = 16384;

int design_n(const CalibrationProblem& p) { return p.design_points > 0 ? p.design_points : 4 * int(p.parameters.size()) + 4; }
int zoom_n(const CalibrationProblem& p) { return p.zoom_points > 0 ? p.zoom_points : 3 * int(p.parameters.size()) + 3; }
int posterior_n(const CalibrationProblem& p) {
  return p.posterior_points > 0 ? p.posterior_points : 2 * int(p.parameters.size()) + 2;
}

// The Gaussian misfit of seed-mean feature vectors against the recordings, with the features whose
// phase has weight 0 left out and the others' covariance scaled by 1 / sqrt(w_i w_j).
class Misfit {
 public:
  Misfit(const Eigen::VectorXd& y_rec, const Eigen::MatrixXd& sigma, const std::vector<double>& weight) {
    for (size_t i = 0; i < weight.size(); ++i)
      if (weight[i] > 0) kept_.push_back(i);
    const Eigen::Index k = static_cast<Eigen::Index>(kept_.size());
    Eigen::MatrixXd s(k, k);
    y_.resize(k);
    for (Eigen::Index a = 0; a < k; ++a) {
      y_[a] = y_rec[kept_[a]];
      for (Eigen::Index b = 0; b < k; ++b)
        s(a, b) = sigma(kept_[a], kept_[b]) / std::sqrt(weight[kept_[a]] * weight[kept_[b]]);
    }
    llt_.compute(s);
    if (llt_.info() != Eigen::Success) throw RunError("calibration: the noise covariance is not positive definite");
  }
  double chi2(const Eigen::VectorXd& y_sim) const {
    Eigen::VectorXd r(y_.size());
    for (Eigen::Index a = 0; a < y_.size(); ++a) r[a] = y_[a] - y_sim[kept_[a]];
    return llt_.matrixL().solve(r).squaredNorm();
  }
  size_t dof_features() const { return kept_.size(); }

 private:
  std::vector<size_t> kept_;
  Eigen::VectorXd y_;
  Eigen::LLT<Eigen::MatrixXd> llt_;
};

struct Posterior {
  std::vector<std::vector<double>> u;
  std::vector<double> w;  // normalised
  Box box;
  double ess = 0.0;
  std::vector<double> mode;
  double mode_chi2 = 0.0;
  // With a feasibility: the share of the posterior's mass over `trusted`, as the response surface has
  // it, that lies where the model cannot run (those samples are given weight 0), and whether every
  // sample lay there (the feasibility is then not applied).
  double infeasible_mass = 0.0;
  bool all_infeasible = false;
};

struct MapContext {
  const stats::Surrogate* s;
  const Misfit* m;
};

double map_objective(unsigned n, const double* x, double*, void* data) {
  const auto* c = static_cast<const MapContext*>(data);
  return c->m->chi2(c->s->predict(std::vector<double>(x, x + n)));
}

Box quantile_box(const Posterior& post, const Box& within, double q, double widen, double min_width) {
  const size_t p = within.dim();
  Box b = within;
  for (size_t d = 0; d < p; ++d) {
    std::vector<std::pair<double, double>> vw;
    vw.reserve(post.u.size());
    for (size_t i = 0; i < post.u.size(); ++i) vw.emplace_back(post.u[i][d], post.w[i]);
    double lo = stats::weighted_quantile(vw, q), hi = stats::weighted_quantile(vw, 1.0 - q);
    const double w = hi - lo;
    lo -= widen * w, hi += widen * w;
    const double need = min_width * (within.hi[d] - within.lo[d]);
    if (hi - lo < need) {
      const double c = 0.5 * (lo + hi);
      lo = c - 0.5 * need, hi = c + 0.5 * need;
    }
    b.lo[d] = std::max(within.lo[d], lo);
    b.hi[d] = std::min(within.hi[d], hi);
  }
  return b;
}

// Importance sampling of the posterior (uniform prior on `trusted`) with a Halton sequence, the
// sampling box shrunk around the mass while the effective sample size is poor; then the mode.
// nu: the degrees of freedom of the measured scatter (packs - 1; 0 before it is measured). With a
// covariance estimated from few packs the likelihood of the features is a multivariate t with nu
// degrees of freedom rather than a Gaussian (heavier tails: wider intervals from fewer packs):
// log L = -(nu + d) / 2 log(1 + chi2 / nu). Its mode is the Gaussian's (a monotone function of chi2).
// `feas`: the prior is uniform over where the model can run, not over the whole box;
// the surface, fitted to the points that ran, extrapolates into regions where the runs failed, and
// those samples get weight 0 (so that the zoom, the posterior's draws and the mode stay where runs
// succeed).
Posterior integrate(const stats::Surrogate& s, const Misfit& m, const Box& trusted, std::uint64_t seed, double nu = 0.0,
                    const stats::Feasibility& feas = {}) {
  const double d = static_cast<double>(m.dof_features());
  auto log_like = [&](double chi2) { return nu > 0 ? -0.5 * (nu + d) * std::log1p(chi2 / nu) : -0.5 * chi2; };
  const bool constrained = feas.constrains();
  Posterior post;
  Box box = trusted;
  for (int iter = 0; iter < 5; ++iter) {
    post.u.assign(kPosteriorSamples, {});
    std::vector<double> chi(kPosteriorSamples);
    std::vector<char> runs(kPosteriorSamples, 1);
    for (size_t i = 0; i < kPosteriorSamples; ++i) {
      post.u[i] = stats::halton(i + 1, box, seed + 7919 * static_cast<std::uint64_t>(iter));
      chi[i] = m.chi2(s.predict(post.u[i]));
      if (constrained) runs[i] = feas.feasible(post.u[i]);
    }
    if (iter == 0 && constrained) {  // the mass beyond what runs, over the whole trusted box
      double lowest = std::numeric_limits<double>::infinity();
      for (double c : chi) lowest = std::min(lowest, c);
      double all = 0, beyond = 0;
      for (size_t i = 0; i < kPosteriorSamples; ++i) {
        const double w = std::exp(log_like(chi[i]) - log_like(lowest));
        all += w;
        if (!runs[i]) beyond += w;
      }
      post.infeasible_mass = beyond / all;
    }
    double best = std::numeric_limits<double>::infinity();
    for (size_t i = 0; i < kPosteriorSamples; ++i)
      if (runs[i]) best = std::min(best, chi[i]);
    if (!std::isfinite(best)) {  // no sample where the model runs: the feasibility is not applied
      post.all_infeasible = true;
      std::fill(runs.begin(), runs.end(), 1);
      for (double c : chi) best = std::min(best, c);
    }
    post.w.resize(kPosteriorSamples);
    double sum = 0, sum2 = 0;
    const double top = log_like(best);
    for (size_t i = 0; i < kPosteriorSamples; ++i) sum += post.w[i] = runs[i] ? std::exp(log_like(chi[i]) - top) : 0.0;
    for (double& w : post.w) {
      w /= sum;
      sum2 += w * w;
    }
    post.ess = 1.0 / sum2;
    post.box = box;
    if (post.ess >= 0.02 * kPosteriorSamples || iter == 4) break;
    const Box next = quantile_box(post, box, 0.0005, 0.3, 0.02);
    double shrink = 1.0;
    for (size_t d = 0; d < box.dim(); ++d) shrink *= (next.hi[d] - next.lo[d]) / (box.hi[d] - box.lo[d]);
    if (shrink > 0.9) break;
    box = next;
  }
  size_t imax = 0;
  for (size_t i = 1; i < post.w.size(); ++i)
    if (post.w[i] > post.w[imax]) imax = i;
  std::vector<double> x = post.u[imax];
  MapContext ctx{&s, &m};
  nlopt::opt opt(nlopt::LN_BOBYQA, static_cast<unsigned>(x.size()));
  opt.set_lower_bounds(trusted.lo);
  opt.set_upper_bounds(trusted.hi);
  opt.set_min_objective(map_objective, &ctx);
  opt.set_xtol_abs(1e-7);
  opt.set_maxeval(2000);
  double f = 0;
  try {
    opt.optimize(x, f);
  } catch (const std::exception&) {
    x = post.u[imax];  // BOBYQA gave up (roundoff): the best sample stands
  }
  const double f_sample = m.chi2(s.predict(post.u[imax]));
  if (!(m.chi2(s.predict(x)) <= f_sample)) x = post.u[imax];
  if (constrained && !post.all_infeasible && !feas.feasible(x)) x = post.u[imax];  // polished out of where runs succeed
  post.mode = x;
  post.mode_chi2 = m.chi2(s.predict(x));
  return post;
}

bool inside(const std::vector<double>& u, const Box& b, double margin) {
  for (size_t d = 0; d < u.size(); ++d) {
    const double w = margin * (b.hi[d] - b.lo[d]);
    if (u[d] < b.lo[d] - w || u[d] > b.hi[d] + w) return false;
  }
  return true;
}

// A point's place in the unit cube of p's free parameters (clamped to it).
std::vector<double> units_of(const CalibrationProblem& p, const std::vector<double>& values) {
  std::vector<double> u(p.parameters.size());
  for (size_t i = 0; i < u.size(); ++i) u[i] = std::clamp(p.parameters[i].unit(values[i]), 0.0, 1.0);
  return u;
}

// Parameter d's estimate from the posterior: the mode, the median and the 95 % interval. `at_edge`:
// the interval reaches the edge of `trusted` (the box the response surface was trusted in) where that
// edge is inside the range; `at_bound`: it reaches a bound of the range.
ParameterEstimate estimate(const FreeParameter& q, const Posterior& post, size_t d, const Box& trusted, bool& at_edge, bool& at_bound) {
  std::vector<std::pair<double, double>> vw;
  vw.reserve(post.u.size());
  for (size_t i = 0; i < post.u.size(); ++i) vw.emplace_back(post.u[i][d], post.w[i]);
  ParameterEstimate e;
  e.key = q.key;
  e.best = q.value(post.mode[d]);
  const double lo = stats::weighted_quantile(vw, 0.025), hi = stats::weighted_quantile(vw, 0.975);
  e.median = q.value(stats::weighted_quantile(vw, 0.5));
  e.lo95 = q.value(lo);
  e.hi95 = q.value(hi);
  e.interval_fraction = hi - lo;
  e.determined = e.interval_fraction <= 0.8;
  const double edge = 0.01 * (trusted.hi[d] - trusted.lo[d]);
  at_edge = (lo - trusted.lo[d] < edge && trusted.lo[d] > 0) || (trusted.hi[d] - hi < edge && trusted.hi[d] < 1);
  at_bound = lo < 0.01 || hi > 0.99;
  return e;
}

class Campaign {
 public:
  Campaign(const CalibrationProblem& p, const TaskRunner& runner, const std::function<void(const CampaignProgress&)>& progress,
           const PriorRuns* prior)
      : p_(p), runner_(runner), progress_(progress), prior_(prior), np_(p.parameters.size()), nf_(p.feature_count()) {
    y_rec_.resize(static_cast<Eigen::Index>(nf_));
    sensor_ = Eigen::MatrixXd::Zero(nf_, nf_);
    size_t off = 0;
    for (const auto& r : p.recordings) {
      const size_t k = r.features.size();
      for (size_t i = 0; i < k; ++i) {
        y_rec_[off + i] = r.features[i];
        for (size_t j = 0; j < k; ++j) sensor_(off + i, off + j) = r.sensor_cov[i * k + j];
      }
      for (size_t i = 0; i < k; ++i) recording_of_.push_back(&r - p.recordings.data());
      off += k;
    }
    features_ = p.features();
    for (const auto& f : features_) {
      const auto it = p.phase_weights.find(f.phase);
      weight_.push_back(it == p.phase_weights.end() ? 1.0 : it->second);
      floor_.push_back(f.phase == "psd" ? kPsdFloor_percent : kTravelFloor_m);
    }
    total_runs_ = campaign_runs(p, prior);
    notices_ = p.notices;
    t0_ = std::chrono::steady_clock::now();
  }

  CampaignResult run();

 private:
  // Runs every point on `seeds` (and the first point also on `extra`); appends them to points_.
  void run_points(const std::string& stage, const std::vector<std::vector<double>>& units,
                  const std::vector<std::uint64_t>& extra = {}, bool keep_curves = false);
  std::vector<double> values_of(const std::vector<double>& u) const {
    std::vector<double> v(np_);
    for (size_t i = 0; i < np_; ++i) v[i] = p_.parameters[i].value(std::clamp(u[i], 0.0, 1.0));
    return v;
  }
  Eigen::MatrixXd sigma(bool with_surrogate) const;
  void measure_tails(const Eigen::MatrixXd& packs, double shrinkage);
  stats::Surrogate fit(const Box* within);
  double best_so_far() const;
  stats::Feasibility feasibility() const {
    std::vector<bool> ran;
    for (const auto& pt : points_) ran.push_back(pt.ok);
    return stats::Feasibility(units_, ran);
  }

  const CalibrationProblem& p_;
  const TaskRunner& runner_;
  const std::function<void(const CampaignProgress&)>& progress_;
  const PriorRuns* prior_;
  size_t np_, nf_;
  std::vector<Feature> features_;
  std::vector<double> weight_, floor_;
  std::vector<size_t> recording_of_;
  Eigen::VectorXd y_rec_;
  Eigen::MatrixXd sensor_, scatter_;  // scatter_: C (between packs); empty until measured
  Eigen::VectorXd loo_;
  double shrinkage_ = 0.0;
  int scatter_packs_ = 0;
  std::vector<PointRecord> points_;
  std::vector<std::vector<double>> units_;  // each point's position in the unit cube
  size_t runs_done_ = 0, total_runs_ = 0;
  std::string stage_;
  std::chrono::steady_clock::time_point t0_;
  std::vector<std::string> notices_;
  std::vector<CampaignResult::Tails> tails_;
};

void Campaign::measure_tails(const Eigen::MatrixXd& packs, double shrinkage) {
  if (packs.rows() < 4) return;
  // Recordings whose features are column for column the same runs' (one peak) form one group.
  std::vector<std::vector<size_t>> cols(p_.recordings.size());
  for (size_t f = 0; f < nf_; ++f) cols[recording_of_[f]].push_back(f);
  std::vector<bool> done(p_.recordings.size(), false);
  for (size_t a = 0; a < cols.size(); ++a) {
    if (done[a] || cols[a].empty()) continue;
    CampaignResult::Tails t;
    for (size_t b = a; b < cols.size(); ++b) {
      bool same = !done[b] && cols[b].size() == cols[a].size();
      for (size_t k = 0; same && k < cols[a].size(); ++k)
        same = packs.col(static_cast<Eigen::Index>(cols[a][k])) == packs.col(static_cast<Eigen::Index>(cols[b][k]));
      if (same) done[b] = true, t.recordings.push_back(b);
    }
    Eigen::MatrixXd x(packs.rows(), static_cast<Eigen::Index>(cols[a].size()));
    for (size_t k = 0; k < cols[a].size(); ++k) x.col(static_cast<Eigen::Index>(k)) = packs.col(static_cast<Eigen::Index>(cols[a][k]));
    const stats::HeavyTailedScatter h = stats::heavy_tailed_scatter(x, shrinkage);
    t.nu = h.nu;
    t.loo_gain = h.loo_log_likelihood - h.gaussian_loo_log_likelihood;
    tails_.push_back(t);
  }
  // Heavy: nu <= 3 with a gain above 10 (Gaussian samples of the small device's size and correlation
  // show that in 3 of 300 cases, its packs in 57 of 60 groups; docs/calibrate.md).
  double worst_nu = std::numeric_limits<double>::infinity(), gain = 0;
  for (const auto& t : tails_)
    if (t.loo_gain > 10 && t.nu <= 3 && t.nu < worst_nu) worst_nu = t.nu, gain = t.loo_gain;
  if (std::isfinite(worst_nu)) {
    std::ostringstream m;
    m.precision(2);
    m << "the scatter between packs is heavy-tailed (a multivariate t with " << worst_nu << " degrees of freedom predicts left-out packs "
      << "better than a Gaussian by " << gain << " in log-likelihood): most packs lie closer together than C's standard deviations "
      << "say, now and then one far off, so the Gaussian misfit judges a typical recording leniently (chi2/dof below 1)";
    notices_.push_back(m.str());
  }
}


void Campaign::run_points(const std::string& stage, const std::vector<std::vector<double>>& units,
                          const std::vector<std::uint64_t>& extra, bool keep_curves) {
  stage_ = stage;
  std::vector<EvaluationTask> tasks;
  std::vector<std::pair<size_t, size_t>> where;  // (point, run)
  const size_t first = points_.size();
  for (size_t k = 0; k < units.size(); ++k) {
    PointRecord pt;
    pt.stage = stage;
    pt.values = values_of(units[k]);
    pt.seeds = p_.seeds;
    if (k == 0) pt.seeds.insert(pt.seeds.end(), extra.begin(), extra.end());
    for (size_t s = 0; s < pt.seeds.size(); ++s) {
      tasks.push_back({pt.values, pt.seeds[s], keep_curves, {}});
      where.emplace_back(first + k, s);
    }
    pt.runs.resize(pt.seeds.size());
    points_.push_back(std::move(pt));
    units_.push_back(units[k]);
  }
  std::vector<EvaluationResult> results(tasks.size());
  std::vector<size_t> left(units.size());
  for (size_t k = 0; k < units.size(); ++k) left[k] = points_[first + k].seeds.size();
  runner_(tasks, results, [&](size_t i) {
    ++runs_done_;
    const auto [pi, ri] = where[i];
    points_[pi].runs[ri] = results[i];
    if (--left[pi - first] == 0) {
      PointRecord& pt = points_[pi];
      pt.ok = std::all_of(pt.runs.begin(), pt.runs.begin() + static_cast<long>(p_.seeds.size()),
                          [](const EvaluationResult& r) { return r.ok; });
      if (pt.ok) {
        pt.mean_features.assign(nf_, 0.0);
        for (size_t s = 0; s < p_.seeds.size(); ++s)
          for (size_t f = 0; f < nf_; ++f) pt.mean_features[f] += pt.runs[s].features.at(f) / double(p_.seeds.size());
      }
    }
    if (progress_) {
      CampaignProgress pr;
      pr.stage = stage_;
      pr.runs_done = runs_done_;
      pr.runs_total = total_runs_;
      pr.best_chi2_per_dof = best_so_far();
      pr.elapsed_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0_).count();
      pr.eta_s = runs_done_ ? pr.elapsed_s / double(runs_done_) * double(total_runs_ - runs_done_) : 0.0;
      progress_(pr);
    }
  });
}

Eigen::MatrixXd Campaign::sigma(bool with_surrogate) const {
  const double n = static_cast<double>(p_.seeds.size());
  Eigen::MatrixXd s = sensor_;
  if (scatter_.size()) {
    for (size_t i = 0; i < nf_; ++i)
      for (size_t j = 0; j < nf_; ++j)
        s(i, j) += scatter_(i, j) * ((recording_of_[i] == recording_of_[j] ? 1.0 : 0.0) + 1.0 / n);
  } else {
    // Before the scatter packs: the spread of the packing seeds at every design point (diagonal).
    Eigen::VectorXd var = Eigen::VectorXd::Zero(nf_);
    double dof = 0;
    for (const auto& pt : points_) {
      if (!pt.ok) continue;
      for (size_t k = 0; k < p_.seeds.size(); ++k)
        for (size_t f = 0; f < nf_; ++f) var[f] += std::pow(pt.runs[k].features[f] - pt.mean_features[f], 2);
      dof += n - 1.0;
    }
    if (dof > 0) s.diagonal() += var / dof * (1.0 + 1.0 / n);
  }
  for (size_t f = 0; f < nf_; ++f) s(f, f) += floor_[f] * floor_[f];
  if (with_surrogate && loo_.size()) s.diagonal() += loo_.cwiseProduct(loo_);
  return s;
}

double Campaign::best_so_far() const {
  double best = kNaN;
  const Misfit m(y_rec_, sigma(false), weight_);
  for (const auto& pt : points_)
    if (pt.ok) {
      const double c = m.chi2(Eigen::Map<const Eigen::VectorXd>(pt.mean_features.data(), nf_)) /
                       std::max<double>(1.0, double(m.dof_features()) - double(np_));
      if (!(c >= best)) best = c;
    }
  return best;
}

stats::Surrogate Campaign::fit(const Box* within) {
  std::vector<size_t> use;
  for (size_t i = 0; i < points_.size(); ++i)
    if (points_[i].ok && (!within || inside(units_[i], *within, 0.1))) use.push_back(i);
  if (within && use.size() < stats::Surrogate::quadratic_terms(np_) + 3) {
    use.clear();
    for (size_t i = 0; i < points_.size(); ++i)
      if (points_[i].ok) use.push_back(i);
  }
  if (use.size() < np_ + 2) {
    std::string why;
    for (const auto& pt : points_)
      if (why.empty()) why = pt.first_error();
    throw InputError("calibration: only " + std::to_string(use.size()) + " of " + std::to_string(points_.size()) +
                     " points ran on every seed (too few for a response surface); first failure: " + why);
  }
  std::vector<std::vector<double>> x;
  Eigen::MatrixXd y(static_cast<Eigen::Index>(use.size()), static_cast<Eigen::Index>(nf_));
  for (size_t k = 0; k < use.size(); ++k) {
    x.push_back(units_[use[k]]);
    for (size_t f = 0; f < nf_; ++f) y(static_cast<Eigen::Index>(k), static_cast<Eigen::Index>(f)) = points_[use[k]].mean_features[f];
  }
  stats::Surrogate s;
  s.fit(x, y);
  loo_ = s.loo_rms();
  return s;
}

CampaignResult Campaign::run() {
  const Box unit = Box::unit(np_);
  Box design_box = unit;
  // 0. The points taken over from another campaign, then the warm start's points, if any.
  if (prior_) {
    size_t taken = 0;
    for (const PointRecord& pt : prior_->points) {
      if (pt.values.size() != np_)
        throw InputError("calibration: a point taken over from " + prior_->from + " has " + std::to_string(pt.values.size()) +
                         " values, expected " + std::to_string(np_));
      if (pt.seeds.size() < p_.seeds.size() || !std::equal(p_.seeds.begin(), p_.seeds.end(), pt.seeds.begin()))
        throw InputError("calibration: a point taken over from " + prior_->from + " ran on other seeds");
      if (pt.ok && pt.mean_features.size() != nf_)
        throw InputError("calibration: a point taken over from " + prior_->from + " has " + std::to_string(pt.mean_features.size()) +
                         " features, expected " + std::to_string(nf_));
      points_.push_back(pt);
      units_.push_back(units_of(p_, pt.values));
      taken += pt.ok;
    }
    if (!prior_->design_lo.empty()) {
      if (prior_->design_lo.size() != np_ || prior_->design_hi.size() != np_)
        throw InputError("calibration: the design box taken over from " + prior_->from + " has the wrong dimension");
      for (size_t d = 0; d < np_; ++d) {
        design_box.lo[d] = std::clamp(prior_->design_lo[d], 0.0, 1.0);
        design_box.hi[d] = std::clamp(prior_->design_hi[d], design_box.lo[d], 1.0);
      }
    }
    std::ostringstream m;
    m << taken << " points (on seeds";
    for (auto seed : p_.seeds) m << " " << seed;
    m << ") taken over from " << prior_->from << " into the response surface"
      << (prior_->scatter_cov.empty() ? "" : ", with its scatter between packs (" + std::to_string(prior_->scatter_packs) + " packs)")
      << (prior_->design_lo.empty() ? "" : "; the design covers the box left open there");
    notices_.push_back(m.str());
  }
  if (!p_.start_points.empty()) {
    std::vector<std::vector<double>> units;
    for (const auto& v : p_.start_points) {
      if (v.size() != np_) throw InputError("calibration: a start point has " + std::to_string(v.size()) + " values, expected " + std::to_string(np_));
      units.push_back(units_of(p_, v));
    }
    run_points("start", units);
  }
  // 1. Design over the whole box (or the box a prior campaign left open).
  run_points("design", stats::maximin_lhs(static_cast<size_t>(design_n(p_)), design_box, 0x5eed0001));
  stats::Surrogate s = fit(nullptr);
  Posterior post = integrate(s, Misfit(y_rec_, sigma(true), weight_), unit, 101, 0.0, feasibility());

  // 2. The scatter between packs at the best point so far (the posterior's mode), unless taken over.
  if (prior_ && !prior_->scatter_cov.empty()) {
    if (prior_->scatter_cov.size() != nf_ * nf_)
      throw InputError("calibration: the scatter taken over from " + prior_->from + " has the wrong size");
    scatter_ = Eigen::Map<const Eigen::MatrixXd>(prior_->scatter_cov.data(), static_cast<Eigen::Index>(nf_), static_cast<Eigen::Index>(nf_));
    shrinkage_ = prior_->shrinkage;
    scatter_packs_ = prior_->scatter_packs;
  } else {
    const size_t scatter_point = points_.size();
    run_points("scatter", {post.mode}, p_.scatter_seeds);
    const PointRecord& pt = points_[scatter_point];
    std::vector<size_t> good;
    for (size_t k = 0; k < pt.runs.size(); ++k)
      if (pt.runs[k].ok) good.push_back(k);
    if (good.size() < 3)
      throw InputError("calibration: fewer than 3 packs ran at the scatter point (" + std::to_string(good.size()) +
                       " of " + std::to_string(pt.runs.size()) + "); cannot measure the scatter between packs");
    Eigen::MatrixXd x(static_cast<Eigen::Index>(good.size()), static_cast<Eigen::Index>(nf_));
    for (size_t k = 0; k < good.size(); ++k)
      for (size_t f = 0; f < nf_; ++f) x(static_cast<Eigen::Index>(k), static_cast<Eigen::Index>(f)) = pt.runs[good[k]].features[f];
    std::vector<int> block(recording_of_.begin(), recording_of_.end());
    const stats::ShrunkCovariance c = stats::shrunk_covariance(x, block);
    scatter_ = c.cov;
    shrinkage_ = c.intensity;
    scatter_packs_ = c.samples;
    measure_tails(x, c.intensity);
    if (c.intensity > 0.5) {
      std::ostringstream m;
      m.precision(2);
      m << "the scatter between packs was measured on " << c.samples << " packs, too few to determine its correlations (shrunk by "
        << c.intensity << " towards none): the misfit of the curve's shape is judged conservatively; 16 packs (14 "
        << "scatter_seeds) determine them";
      notices_.push_back(m.str());
    }
  }
  s = fit(nullptr);
  const double nu = std::max(1.0, double(scatter_packs_ - 1));
  post = integrate(s, Misfit(y_rec_, sigma(true), weight_), unit, 202, nu, feasibility());

  // 3. Zoom: a design over the box that holds the posterior.
  const Box zoom = quantile_box(post, unit, 0.005, 0.25, 0.1);
  run_points("zoom", stats::maximin_lhs(static_cast<size_t>(zoom_n(p_)), zoom, 0x5eed0003));
  s = fit(&zoom);
  Box trusted = zoom;
  for (size_t d = 0; d < np_; ++d) {  // the surrogate is trusted over the fitted points' box (+10 %)
    const double w = 0.1 * (zoom.hi[d] - zoom.lo[d]);
    trusted.lo[d] = std::max(0.0, zoom.lo[d] - w), trusted.hi[d] = std::min(1.0, zoom.hi[d] + w);
  }
  if (!s.quadratic()) trusted = unit;
  post = integrate(s, Misfit(y_rec_, sigma(true), weight_), trusted, 303, nu, feasibility());

  // 4. Points drawn from the posterior (systematic resampling of the weighted samples).
  {
    const size_t n = static_cast<size_t>(posterior_n(p_));
    std::vector<std::vector<double>> draws;
    std::vector<size_t> picked;
    double acc = 0;
    size_t i = 0;
    for (size_t k = 0; k < n; ++k) {
      const double target = (static_cast<double>(k) + 0.5) / static_cast<double>(n);
      while (i + 1 < post.w.size() && acc + post.w[i] < target) acc += post.w[i++];
      size_t j = i;
      while (std::find(picked.begin(), picked.end(), j) != picked.end() && j + 1 < post.w.size()) ++j;
      picked.push_back(j);
      draws.push_back(post.u[j]);
    }
    run_points("posterior", draws);
  }
  s = fit(&zoom);
  post = integrate(s, Misfit(y_rec_, sigma(true), weight_), trusted, 404, nu, feasibility());

  // 5. The best fit, run on every seed with its curves. The mode lies where the runs so far say the
  // model runs, but it may still fail there (its samples pulverise short of the boundary the runs
  // have drawn): the best fit is then the run point of lowest chi2 instead, run again with its curves.
  size_t best = points_.size();
  std::string mode_failure;
  run_points("best", {post.mode}, {}, true);
  if (!points_[best].ok) {
    const Misfit m(y_rec_, sigma(false), weight_);
    std::optional<size_t> fallback;
    double lowest = std::numeric_limits<double>::infinity();
    for (size_t k = 0; k < best; ++k)
      if (points_[k].ok) {
        const double c = m.chi2(Eigen::Map<const Eigen::VectorXd>(points_[k].mean_features.data(), nf_));
        if (c < lowest) lowest = c, fallback = k;
      }
    if (fallback) {
      mode_failure = points_[best].first_error();
      std::ostringstream msg;
      msg.precision(4);
      msg << "the posterior's mode could not be run (" << mode_failure << "); the best fit is the run point of lowest chi2 ("
          << lowest << ", stage " << points_[*fallback].stage << ") instead: the recordings pull the model to where its samples fail";
      notices_.push_back(msg.str());
      const std::vector<double> u = units_[*fallback];
      total_runs_ += p_.seeds.size();
      best = points_.size();
      run_points("best", {u}, {}, true);
    }
  }

  CampaignResult out;
  {  // Points left out of the response surface: a run failed or was stopped on one of their packs.
    size_t left_out = 0;
    std::string first;
    for (const auto& pt : points_)
      if (!pt.ok) {
        ++left_out;
        if (first.empty()) first = pt.first_error();
      }
    if (left_out > 0)
      notices_.push_back(std::to_string(left_out) + " of " + std::to_string(points_.size()) +
                         " points are left out of the response surface (a run failed or stopped; the first: " + first + ")");
  }
  const Misfit real(y_rec_, sigma(false), weight_);
  for (auto& pt : points_)
    pt.chi2 = pt.ok ? real.chi2(Eigen::Map<const Eigen::VectorXd>(pt.mean_features.data(), nf_)) : kNaN;
  // Parameters: the mode, and the posterior's quantiles.
  for (size_t d = 0; d < np_; ++d) {
    bool at_edge = false, at_bound = false;
    out.parameters.push_back(estimate(p_.parameters[d], post, d, trusted, at_edge, at_bound));
    const std::string& key = out.parameters.back().key;
    if (at_edge) notices_.push_back(key + ": the posterior reaches the edge of the refined box; its interval may be too narrow");
    if (at_bound) notices_.push_back(key + ": the 95 % interval reaches a bound of the given range");
  }
  // Correlations (in the unit cube: linear or logarithmic per parameter).
  std::vector<double> mean(np_, 0.0);
  for (size_t i = 0; i < post.u.size(); ++i)
    for (size_t d = 0; d < np_; ++d) mean[d] += post.w[i] * post.u[i][d];
  Eigen::MatrixXd cov = Eigen::MatrixXd::Zero(np_, np_);
  for (size_t i = 0; i < post.u.size(); ++i)
    for (size_t a = 0; a < np_; ++a)
      for (size_t b = 0; b < np_; ++b) cov(a, b) += post.w[i] * (post.u[i][a] - mean[a]) * (post.u[i][b] - mean[b]);
  out.correlation.assign(np_, std::vector<double>(np_, 0.0));
  for (size_t a = 0; a < np_; ++a)
    for (size_t b = 0; b < np_; ++b) out.correlation[a][b] = cov(a, b) / std::sqrt(cov(a, a) * cov(b, b));

  // Misfit by phase at the best fit (real runs: no surrogate error).
  const PointRecord& bp = points_[best];
  out.best_point = best;
  out.mode_failure = mode_failure;
  out.infeasible_mass = post.infeasible_mass;
  if (post.all_infeasible)
    notices_.push_back("no sample of the posterior lay where the runs so far say the model runs: the posterior is the response "
                       "surface's over the whole box, where the model may not run");
  else if (post.infeasible_mass > 0.001) {
    std::ostringstream m;
    m.precision(2);
    m << 100 * post.infeasible_mass << " % of the posterior's mass, as the response surface extrapolates it, lies where the runs "
      << "so far say the model fails (a logistic boundary between the points that ran and those that failed); the posterior is "
      << "confined to where the model runs";
    notices_.push_back(m.str());
  }
  if (!bp.ok) {
    notices_.push_back("the best fit's runs failed: " + bp.first_error());
  } else {
    const Eigen::MatrixXd sig = sigma(false);
    std::map<std::string, std::vector<size_t>> by_phase;
    for (size_t f = 0; f < nf_; ++f)
      if (weight_[f] > 0) by_phase[features_[f].phase].push_back(f);
    auto chi2_of = [&](const std::vector<size_t>& idx) {
      Eigen::MatrixXd ss(idx.size(), idx.size());
      Eigen::VectorXd r(idx.size());
      for (size_t a = 0; a < idx.size(); ++a) {
        r[a] = y_rec_[idx[a]] - bp.mean_features[idx[a]];
        for (size_t b = 0; b < idx.size(); ++b) ss(a, b) = sig(idx[a], idx[b]);
      }
      return r.dot(ss.llt().solve(r));
    };
    auto pvalue = [](double chi2, double dof) { return dof > 0 ? boost::math::gamma_q(0.5 * dof, 0.5 * chi2) : kNaN; };
    for (const auto& [phase, idx] : by_phase) {
      const double c = chi2_of(idx);
      out.misfit["by_phase"][phase] = {{"chi2", c}, {"dof", idx.size()}, {"chi2_per_dof", c / double(idx.size())},
                                       {"p_value", pvalue(c, double(idx.size()))}, {"features", idx.size()}};
    }
    const double total = real.chi2(Eigen::Map<const Eigen::VectorXd>(bp.mean_features.data(), nf_));
    const double dof = std::max(1.0, double(real.dof_features()) - double(np_));
    out.misfit["total"] = {{"chi2", total}, {"dof", dof}, {"chi2_per_dof", total / dof}, {"p_value", pvalue(total, dof)}};
    out.misfit["note"] =
        "chi2 of the recordings' features against the best fit's seed mean, with the noise covariance (scatter "
        "between packs, the seed mean's own error, sensor noise); dof = features - free parameters in total, features per phase";
  }
  out.points = points_;
  out.taken_over = prior_ ? prior_->points.size() : 0;
  out.recording_features.assign(y_rec_.data(), y_rec_.data() + nf_);
  for (size_t f = 0; f < nf_; ++f) {
    out.scatter_sd.push_back(std::sqrt(scatter_(f, f)));
    out.sensor_sd.push_back(std::sqrt(sensor_(f, f)));
    out.surrogate_sd.push_back(loo_.size() ? loo_[f] : 0.0);
  }
  {
    const Eigen::MatrixXd sig = sigma(false);
    out.noise_covariance.assign(sig.data(), sig.data() + sig.size());  // symmetric: the order does not matter
    out.scatter_cov.assign(scatter_.data(), scatter_.data() + scatter_.size());
  }
  out.shrinkage = shrinkage_;
  out.scatter_packs = scatter_packs_;
  out.tails = tails_;
  // A thousand posterior draws for the pair plots, and the boxes.
  {
    const size_t n = 1000;
    double acc = 0;
    size_t i = 0;
    for (size_t k = 0; k < n; ++k) {
      const double target = (static_cast<double>(k) + 0.5) / static_cast<double>(n);
      while (i + 1 < post.w.size() && acc + post.w[i] < target) acc += post.w[i++];
      out.posterior["draws"].push_back(values_of(post.u[i]));
    }
    out.posterior["effective_samples"] = post.ess;
    out.posterior["samples"] = post.u.size();
    auto box_json = [&](const Box& b) {
      nlohmann::json j;
      for (size_t d = 0; d < np_; ++d) j[p_.parameters[d].key] = {p_.parameters[d].value(b.lo[d]), p_.parameters[d].value(b.hi[d])};
      return j;
    };
    out.posterior["zoom_box"] = box_json(zoom);
    out.posterior["trusted_box"] = box_json(trusted);
    out.posterior["sampled_box"] = box_json(post.box);
    out.posterior["response_surface"] = s.quadratic() ? "quadratic" : "linear";
    out.posterior["surrogate_mode_chi2"] = post.mode_chi2;
    out.posterior["infeasible_mass"] = post.infeasible_mass;
  }
  out.notices = notices_;
  return out;
}

}  // namespace

size_t campaign_runs(const CalibrationProblem& p, const PriorRuns* prior) {
  const size_t n = p.seeds.size();
  const bool scatter = !prior || prior->scatter_cov.empty();  // its point runs on the seeds and the scatter seeds
  return static_cast<size_t>(design_n(p) + zoom_n(p) + posterior_n(p) + (scatter ? 2 : 1) + static_cast<int>(p.start_points.size())) * n +
         (scatter ? p.scatter_seeds.size() : 0);
}

namespace {
// The phase weights of p's features, 0 where `keep` (when given) drops one.
std::vector<double> feature_weights(const CalibrationProblem& p, const std::vector<bool>& keep) {
  std::vector<double> weight;
  for (const auto& f : p.features()) {
    const auto it = p.phase_weights.find(f.phase);
    weight.push_back(it == p.phase_weights.end() ? 1.0 : it->second);
  }
  if (!keep.empty()) {
    if (keep.size() != weight.size())
      throw InputError("calibration: " + std::to_string(keep.size()) + " feature flags for " + std::to_string(weight.size()) + " features");
    for (size_t f = 0; f < weight.size(); ++f)
      if (!keep[f]) weight[f] = 0.0;
  }
  return weight;
}
}  // namespace

double chi2_under(const CalibrationProblem& p, const CampaignResult& noise, const std::vector<double>& mean_features,
                  const std::vector<bool>& keep) {
  const size_t n = noise.recording_features.size();
  if (mean_features.size() != n || noise.noise_covariance.size() != n * n)
    throw InputError("chi2_under: " + std::to_string(mean_features.size()) + " features against a noise of " + std::to_string(n));
  const std::vector<double> weight = feature_weights(p, keep);
  const Eigen::Map<const Eigen::MatrixXd> sigma(noise.noise_covariance.data(), static_cast<Eigen::Index>(n), static_cast<Eigen::Index>(n));
  const Misfit m(Eigen::Map<const Eigen::VectorXd>(noise.recording_features.data(), static_cast<Eigen::Index>(n)), sigma, weight);
  return m.chi2(Eigen::Map<const Eigen::VectorXd>(mean_features.data(), static_cast<Eigen::Index>(n)));
}

PartialFit fit_part(const CalibrationProblem& p, const CampaignResult& r, const std::vector<bool>& keep) {
  const size_t np = p.parameters.size(), nf = r.recording_features.size();
  if (nf != p.feature_count() || r.noise_covariance.size() != nf * nf)
    throw InputError("fit_part: the campaign's results do not belong to this problem");
  const std::vector<double> weight = feature_weights(p, keep);
  PartialFit out;
  out.features = static_cast<size_t>(std::count_if(weight.begin(), weight.end(), [](double w) { return w > 0; }));
  if (out.features == 0) throw InputError("fit_part: no feature kept");
  // The box the campaign trusted its response surface in (its zoom, widened), in the unit cube.
  Box trusted = Box::unit(np);
  if (r.posterior.contains("trusted_box"))
    for (size_t d = 0; d < np; ++d) {
      const auto& b = r.posterior["trusted_box"].at(p.parameters[d].key);
      trusted.lo[d] = std::clamp(p.parameters[d].unit(b[0].get<double>()), 0.0, 1.0);
      trusted.hi[d] = std::clamp(p.parameters[d].unit(b[1].get<double>()), 0.0, 1.0);
    }
  std::vector<size_t> use;
  for (size_t i = 0; i < r.points.size(); ++i)
    if (r.points[i].ok && inside(units_of(p, r.points[i].values), trusted, 0.1)) use.push_back(i);
  if (use.size() < stats::Surrogate::quadratic_terms(np) + 3) {  // too few inside: all points, the whole box
    use.clear();
    for (size_t i = 0; i < r.points.size(); ++i)
      if (r.points[i].ok) use.push_back(i);
    trusted = Box::unit(np);
  }
  if (use.size() < np + 2) throw InputError("fit_part: too few points ran on every seed for a response surface");
  std::vector<std::vector<double>> x;
  Eigen::MatrixXd y(static_cast<Eigen::Index>(use.size()), static_cast<Eigen::Index>(nf));
  for (size_t k = 0; k < use.size(); ++k) {
    x.push_back(units_of(p, r.points[use[k]].values));
    for (size_t f = 0; f < nf; ++f) y(static_cast<Eigen::Index>(k), static_cast<Eigen::Index>(f)) = r.points[use[k]].mean_features[f];
  }
  stats::Surrogate s;
  s.fit(x, y);
  Eigen::MatrixXd sigma = Eigen::Map<const Eigen::MatrixXd>(r.noise_covariance.data(), static_cast<Eigen::Index>(nf), static_cast<Eigen::Index>(nf));
  sigma.diagonal() += s.loo_rms().cwiseProduct(s.loo_rms());
  const Misfit m(Eigen::Map<const Eigen::VectorXd>(r.recording_features.data(), static_cast<Eigen::Index>(nf)), sigma, weight);
  const double nu = std::max(1.0, double(r.scatter_packs - 1));
  std::vector<std::vector<double>> at;
  std::vector<bool> ran;
  for (const auto& pt : r.points) at.push_back(units_of(p, pt.values)), ran.push_back(pt.ok);
  const stats::Feasibility feas(at, ran);
  const Posterior post = integrate(s, m, trusted, 505, nu, feas);
  for (size_t d = 0; d < np; ++d) {
    bool at_edge = false, at_bound = false;
    out.parameters.push_back(estimate(p.parameters[d], post, d, trusted, at_edge, at_bound));
    out.best.push_back(out.parameters.back().best);
    if (at_edge) out.notices.push_back(out.parameters.back().key + ": the part's posterior reaches the edge of the box the response surface is trusted in");
  }
  return out;
}

CampaignResult run_campaign(const CalibrationProblem& p, const TaskRunner& runner,
                            const std::function<void(const CampaignProgress&)>& progress, const PriorRuns* prior) {
  if (p.parameters.empty()) throw InputError("calibration: no free parameters");
  if (p.recordings.empty()) throw InputError("calibration: no recordings");
  Campaign c(p, runner, progress, prior);
  return c.run();
}

}  // namespace ballast::sim
