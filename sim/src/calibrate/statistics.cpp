#include "ballast/sim/calibrate/statistics.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <stdexcept>
#include <vector>

namespace ballast::sim::stats {

std::uint64_t SplitMix::next() {
  std::uint64_t z = (s_ += 0x9e3779b97f4a7c15ull);
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
  return z ^ (z >> 31);
}

double SplitMix::uniform() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }

std::vector<std::vector<double>> maximin_lhs(size_t n, const Box& box, std::uint64_t seed, int tries) {
  const size_t p = box.dim();
  SplitMix rng(seed);
  std::vector<std::vector<double>> best;
  double best_d = -1.0;
  for (int t = 0; t < tries; ++t) {
    std::vector<std::vector<double>> u(n, std::vector<double>(p));
    for (size_t d = 0; d < p; ++d) {
      std::vector<size_t> perm(n);
      for (size_t i = 0; i < n; ++i) perm[i] = i;
      for (size_t i = n; i > 1; --i) std::swap(perm[i - 1], perm[rng.next() % i]);  // Fisher–Yates
      for (size_t i = 0; i < n; ++i) u[i][d] = (static_cast<double>(perm[i]) + rng.uniform()) / static_cast<double>(n);
    }
    double dmin = std::numeric_limits<double>::infinity();
    for (size_t i = 0; i < n; ++i)
      for (size_t j = i + 1; j < n; ++j) {
        double s = 0;
        for (size_t d = 0; d < p; ++d) s += (u[i][d] - u[j][d]) * (u[i][d] - u[j][d]);
        dmin = std::min(dmin, s);
      }
    if (dmin > best_d) best_d = dmin, best = std::move(u);
  }
  for (auto& x : best)
    for (size_t d = 0; d < p; ++d) x[d] = box.lo[d] + x[d] * (box.hi[d] - box.lo[d]);
  return best;
}

std::vector<double> halton(std::uint64_t i, const Box& box, std::uint64_t seed) {
  static const int primes[] = {2, 3, 5, 7, 11, 13, 17, 19, 23, 29, 31, 37, 41, 43, 47, 53, 59, 61, 67, 71};
  const size_t p = box.dim();
  SplitMix rng(seed);
  std::vector<double> x(p);
  for (size_t d = 0; d < p; ++d) {
    const int b = primes[d % 20];
    double f = 1.0, r = 0.0;
    for (std::uint64_t k = i; k > 0; k /= b) {
      f /= b;
      r += f * static_cast<double>(k % b);
    }
    r += rng.uniform();
    r -= std::floor(r);
    x[d] = box.lo[d] + r * (box.hi[d] - box.lo[d]);
  }
  return x;
}

Eigen::RowVectorXd Surrogate::basis(const std::vector<double>& x) const {
  const size_t n = quadratic_ ? quadratic_terms(p_) : 1 + p_;
  Eigen::RowVectorXd b(n);
  size_t k = 0;
  b[k++] = 1.0;
  for (size_t i = 0; i < p_; ++i) b[k++] = x[i] - 0.5;
  if (quadratic_)
    for (size_t i = 0; i < p_; ++i)
      for (size_t j = i; j < p_; ++j) b[k++] = (x[i] - 0.5) * (x[j] - 0.5);
  return b;
}

void Surrogate::fit(const std::vector<std::vector<double>>& x, const Eigen::MatrixXd& y) {
  p_ = x.empty() ? 0 : x.front().size();
  const size_t n = x.size();
  // A quadratic needs some points to spare for its leave-one-out error to mean anything.
  quadratic_ = n >= quadratic_terms(p_) + 3;
  Eigen::MatrixXd a(n, quadratic_ ? quadratic_terms(p_) : 1 + p_);
  for (size_t i = 0; i < n; ++i) a.row(i) = basis(x[i]);
  const Eigen::CompleteOrthogonalDecomposition<Eigen::MatrixXd> qr(a);
  coef_ = qr.solve(y);
  // Leave-one-out residuals e_i / (1 - h_ii) with the hat matrix H = A (A^T A)^+ A^T.
  const Eigen::MatrixXd pinv = qr.pseudoInverse();
  const Eigen::MatrixXd resid = y - a * coef_;
  loo_ = Eigen::VectorXd::Zero(y.cols());
  for (size_t i = 0; i < n; ++i) {
    const double h = a.row(i).dot(pinv.col(i));
    const double s = 1.0 / std::max(1.0 - h, 1e-3);
    for (Eigen::Index f = 0; f < y.cols(); ++f) loo_[f] += resid(i, f) * resid(i, f) * s * s;
  }
  loo_ = (loo_ / std::max<double>(1.0, static_cast<double>(n))).cwiseSqrt();
}

Eigen::VectorXd Surrogate::predict(const std::vector<double>& x) const { return (basis(x) * coef_).transpose(); }

namespace {
// The rows of x (samples x features) centred and scaled to unit sd per column (a column without
// spread stays zero), and each column's sd.
Eigen::MatrixXd standardised(const Eigen::MatrixXd& x, Eigen::VectorXd& sd) {
  const Eigen::Index n = x.rows(), m = x.cols();
  const Eigen::MatrixXd c = x.rowwise() - x.colwise().mean();
  sd.resize(m);
  Eigen::MatrixXd z = Eigen::MatrixXd::Zero(n, m);
  for (Eigen::Index j = 0; j < m; ++j) {
    sd[j] = std::sqrt(c.col(j).squaredNorm() / static_cast<double>(n - 1));
    if (sd[j] > 0) z.col(j) = c.col(j) / sd[j];
  }
  return z;
}

// The sample correlation matrix of standardised rows z (0 between a column without spread and any other).
Eigen::MatrixXd correlation(const Eigen::MatrixXd& z) {
  Eigen::MatrixXd r = z.transpose() * z / static_cast<double>(z.rows() - 1);
  r.diagonal().setOnes();
  return r;
}
}  // namespace

ShrunkCovariance shrunk_covariance(const Eigen::MatrixXd& x, const std::vector<int>& block) {
  ShrunkCovariance out;
  const Eigen::Index n = x.rows(), m = x.cols();
  if (!block.empty() && static_cast<Eigen::Index>(block.size()) != m)
    throw std::invalid_argument("shrunk_covariance: expected one block per feature");
  out.samples = static_cast<int>(n);
  out.cov = Eigen::MatrixXd::Zero(m, m);
  if (n < 2) return out;
  Eigen::VectorXd sd;
  const Eigen::MatrixXd z = standardised(x, sd);
  const Eigen::MatrixXd r = correlation(z);
  // The intensity that minimises the expected squared error of the shrunk correlations (Schäfer &
  // Strimmer 2005, target "D": variances kept, correlations shrunk towards zero) is
  //   lambda = sum Var(r_ij) / sum r_ij^2   over the pairs i < j (within a block, when blocks are given).
  // Var(r_ij) is the jackknife's (leave one sample out): it needs no assumption on the distribution,
  // and unlike Schäfer–Strimmer's plug-in (the variance of the products of standardised values, which
  // stays near 1 + r^2 however well a correlation is determined) it knows that a correlation near 1
  // between two travels of one curve is well determined by a dozen packs.
  //
  // With no more samples than the features of a block, the sample covariance is singular within it and
  // the inverse that a misfit takes depends on the shrinkage alone; there the jackknife's small
  // variances (small by chance, with few samples) would leave directions no sample spans nearly
  // without noise; Schäfer–Strimmer's plug-in, whose variance of a correlation does not fall with its
  // strength, cannot come out near zero that way and is used instead.
  std::map<int, Eigen::Index> block_size;
  for (Eigen::Index j = 0; j < m; ++j) ++block_size[block.empty() ? 0 : block[static_cast<size_t>(j)]];
  Eigen::Index widest = 0;
  for (const auto& [b, k] : block_size) widest = std::max(widest, k);
  out.jackknife = n >= 4 && widest < n;
  const double nn = static_cast<double>(n);
  // The jackknife's sums over the leave-one-out correlation matrices (their sum and sum of squares).
  Eigen::MatrixXd jack_sum, jack_sq;
  if (out.jackknife) {
    jack_sum = jack_sq = Eigen::MatrixXd::Zero(m, m);
    Eigen::VectorXd unused;
    for (Eigen::Index k = 0; k < n; ++k) {
      Eigen::MatrixXd rest(n - 1, m);
      for (Eigen::Index i = 0, row = 0; i < n; ++i)
        if (i != k) rest.row(row++) = x.row(i);
      const Eigen::MatrixXd rk = correlation(standardised(rest, unused));
      jack_sum += rk;
      jack_sq += rk.cwiseProduct(rk);
    }
  }
  auto variance = [&](Eigen::Index i, Eigen::Index j) {
    if (out.jackknife)  // (n - 1) / n sum_k (r_k - mean)^2
      return (nn - 1.0) / nn * std::max(0.0, jack_sq(i, j) - jack_sum(i, j) * jack_sum(i, j) / nn);
    const Eigen::VectorXd w = z.col(i).cwiseProduct(z.col(j));
    return nn / std::pow(nn - 1.0, 3) * (w.array() - w.mean()).square().sum();
  };
  double num = 0, den = 0;
  for (Eigen::Index i = 0; i < m; ++i)
    for (Eigen::Index j = i + 1; j < m; ++j) {
      if (!block.empty() && block[static_cast<size_t>(i)] != block[static_cast<size_t>(j)]) continue;
      num += variance(i, j);
      den += r(i, j) * r(i, j);
    }
  out.intensity = den > 0 ? std::clamp(num / den, 0.0, 1.0) : 1.0;
  for (Eigen::Index i = 0; i < m; ++i)
    for (Eigen::Index j = 0; j < m; ++j)
      out.cov(i, j) = (i == j ? 1.0 : (1.0 - out.intensity) * r(i, j)) * sd[i] * sd[j];
  return out;
}

namespace {
// The correlations of S shrunk by lam towards zero, its variances kept.
Eigen::MatrixXd shrink_correlations(const Eigen::MatrixXd& S, double lam) {
  Eigen::MatrixXd out = (1.0 - lam) * S;
  out.diagonal() = S.diagonal();
  return out;
}

// EM for a multivariate t with ν degrees of freedom (infinity: the Gaussian's one step), the scale's
// correlations shrunk by lam at every step.
void t_em(const Eigen::MatrixXd& z, double nu, double lam, Eigen::VectorXd& mu, Eigen::MatrixXd& P) {
  const Eigen::Index n = z.rows(), d = z.cols();
  Eigen::VectorXd w = Eigen::VectorXd::Ones(n);
  bool converged = false;
  for (int it = 0;; ++it) {
    // M: the weighted mean and scale; E (at most 200 times): each sample's weight (ν + d) / (ν + δ).
    mu = (z.transpose() * w) / w.sum();
    const Eigen::MatrixXd c = z.rowwise() - mu.transpose();
    P = shrink_correlations(c.transpose() * w.asDiagonal() * c / static_cast<double>(n - 1), lam);
    if (std::isinf(nu) || converged || it == 200) return;
    const Eigen::MatrixXd y = Eigen::LLT<Eigen::MatrixXd>(P).matrixL().solve(c.transpose());
    Eigen::VectorXd next(n);
    for (Eigen::Index k = 0; k < n; ++k) next[k] = (nu + static_cast<double>(d)) / (nu + y.col(k).squaredNorm());
    converged = (next - w).cwiseAbs().maxCoeff() < 1e-10;
    w = next;
  }
}

// log density of a multivariate t (ν; infinity: Gaussian) at Mahalanobis distance q with log det of
// the scale logdet, in d dimensions.
double t_log_density(double q, double logdet, double d, double nu) {
  if (std::isinf(nu)) return -0.5 * (q + logdet + d * std::log(2.0 * M_PI));
  return std::lgamma(0.5 * (nu + d)) - std::lgamma(0.5 * nu) - 0.5 * d * std::log(nu * M_PI) - 0.5 * logdet -
         0.5 * (nu + d) * std::log1p(q / nu);
}
}  // namespace

HeavyTailedScatter heavy_tailed_scatter(const Eigen::MatrixXd& x, double shrinkage) {
  const Eigen::Index n = x.rows(), d = x.cols();
  if (n < 4 || d < 1) throw std::invalid_argument("heavy_tailed_scatter: expected at least 4 samples of at least 1 feature");
  // Standardised columns; a column without spread gets a tiny variance (it adds the same to every ν).
  const Eigen::VectorXd mean = x.colwise().mean().transpose();
  Eigen::VectorXd sd(d);
  double smallest = std::numeric_limits<double>::infinity();
  for (Eigen::Index j = 0; j < d; ++j) {
    sd[j] = std::sqrt((x.col(j).array() - mean[j]).square().sum() / static_cast<double>(n - 1));
    if (sd[j] > 0) smallest = std::min(smallest, sd[j]);
  }
  if (!std::isfinite(smallest)) smallest = 1.0;
  Eigen::MatrixXd z(n, d);
  for (Eigen::Index j = 0; j < d; ++j) {
    if (!(sd[j] > 0)) sd[j] = 1e-3 * smallest;
    z.col(j) = (x.col(j).array() - mean[j]) / sd[j];
  }
  auto floored = [&](Eigen::MatrixXd P) {
    for (Eigen::Index j = 0; j < d; ++j) P(j, j) = std::max(P(j, j), 1e-6);
    return P;
  };
  const double inf = std::numeric_limits<double>::infinity();
  const std::vector<double> nus = {1, 1.5, 2, 3, 4, 6, 8, 12, 20, 40, inf};
  std::vector<double> cs;
  for (int i = 0; i < 50; ++i) cs.push_back(0.03 * std::pow(4.0 / 0.03, i / 49.0));
  const double dd = static_cast<double>(d), inflate = 1.0 + 1.0 / static_cast<double>(n - 1);
  HeavyTailedScatter out;
  out.samples = static_cast<int>(n);
  out.loo_log_likelihood = out.gaussian_loo_log_likelihood = -inf;
  double best_c = 1.0;
  for (double nu : nus) {
    // Each left-out sample's Mahalanobis distance and log det under the others' fit (scale factor 1).
    std::vector<double> q(static_cast<size_t>(n)), logdet(static_cast<size_t>(n));
    for (Eigen::Index k = 0; k < n; ++k) {
      Eigen::MatrixXd rest(n - 1, d);
      for (Eigen::Index i = 0, r = 0; i < n; ++i)
        if (i != k) rest.row(r++) = z.row(i);
      Eigen::VectorXd mu;
      Eigen::MatrixXd P;
      t_em(rest, nu, shrinkage, mu, P);
      const Eigen::LLT<Eigen::MatrixXd> llt(floored(P) * inflate);
      const Eigen::MatrixXd L = llt.matrixL();
      q[static_cast<size_t>(k)] = L.triangularView<Eigen::Lower>().solve(z.row(k).transpose() - mu).squaredNorm();
      logdet[static_cast<size_t>(k)] = 2.0 * L.diagonal().array().log().sum();
    }
    for (double c : cs) {
      double ll = 0;
      for (size_t k = 0; k < q.size(); ++k) ll += t_log_density(q[k] / c, logdet[k] + dd * std::log(c), dd, nu);
      if (ll > out.loo_log_likelihood) out.loo_log_likelihood = ll, out.nu = nu, best_c = c;
      if (std::isinf(nu)) out.gaussian_loo_log_likelihood = std::max(out.gaussian_loo_log_likelihood, ll);
    }
  }
  Eigen::VectorXd mu;
  Eigen::MatrixXd P;
  t_em(z, out.nu, shrinkage, mu, P);
  P = floored(P) * best_c;
  out.mean = mean + sd.cwiseProduct(mu);
  out.scale = sd.asDiagonal() * P * sd.asDiagonal();
  return out;
}

double median(std::vector<double> v) {
  if (v.empty()) return std::nan("");
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

double weighted_quantile(std::vector<std::pair<double, double>> vw, double q) {
  if (vw.empty()) return std::nan("");
  std::sort(vw.begin(), vw.end());
  double total = 0;
  for (const auto& [v, w] : vw) total += w;
  double acc = 0;
  for (const auto& [v, w] : vw) {
    acc += w;
    if (acc >= q * total) return v;
  }
  return vw.back().first;
}

double box_least_squares(const Eigen::MatrixXd& A, const Eigen::VectorXd& r, const Eigen::VectorXd& lo,
                         const Eigen::VectorXd& hi, Eigen::VectorXd& best_x) {
  const Eigen::Index k = A.cols();
  if (k > 8 || lo.size() != k || hi.size() != k || A.rows() != r.size())
    throw std::invalid_argument("box_least_squares: expected at most 8 variables and matching sizes");
  // Faces with every variable at a bound are points of the box: some face is always feasible.
  double best = std::numeric_limits<double>::infinity();
  best_x = lo;
  long faces = 1;
  for (Eigen::Index i = 0; i < k; ++i) faces *= 3;
  for (long face = 0; face < faces; ++face) {
    Eigen::VectorXd x = Eigen::VectorXd::Zero(k);
    std::vector<Eigen::Index> free;
    long code = face;
    for (Eigen::Index i = 0; i < k; ++i, code /= 3) {
      if (code % 3 == 0) free.push_back(i);
      else x[i] = code % 3 == 1 ? lo[i] : hi[i];
    }
    Eigen::VectorXd rest = r - A * x;
    if (!free.empty()) {
      Eigen::MatrixXd Af(A.rows(), static_cast<Eigen::Index>(free.size()));
      for (size_t c = 0; c < free.size(); ++c) Af.col(static_cast<Eigen::Index>(c)) = A.col(free[c]);
      const Eigen::VectorXd xf = Af.colPivHouseholderQr().solve(rest);
      bool inside = xf.allFinite();
      for (size_t c = 0; c < free.size() && inside; ++c) {
        const Eigen::Index i = free[c];
        inside = xf[static_cast<Eigen::Index>(c)] >= lo[i] - 1e-12 && xf[static_cast<Eigen::Index>(c)] <= hi[i] + 1e-12;
        x[i] = xf[static_cast<Eigen::Index>(c)];
      }
      if (!inside) continue;
      rest = r - A * x;
    }
    if (rest.squaredNorm() < best) best = rest.squaredNorm(), best_x = x;
  }
  return best;
}

Feasibility::Feasibility(const std::vector<std::vector<double>>& u, const std::vector<bool>& ran) {
  const size_t n = u.size();
  const size_t n_ran = static_cast<size_t>(std::count(ran.begin(), ran.end(), true));
  if (n == 0 || n_ran == 0 || n_ran == n) return;
  const size_t p = u.front().size();
  const Eigen::Index k = static_cast<Eigen::Index>(1 + p);
  Eigen::MatrixXd x(static_cast<Eigen::Index>(n), k);
  Eigen::VectorXd y(static_cast<Eigen::Index>(n));
  for (size_t i = 0; i < n; ++i) {
    const auto r = static_cast<Eigen::Index>(i);
    x(r, 0) = 1.0;
    for (size_t d = 0; d < p; ++d) x(r, static_cast<Eigen::Index>(1 + d)) = u[i][d] - 0.5;
    y[r] = ran[i] ? 1.0 : 0.0;
  }
  // The ridge: small enough for a sharp boundary between separable points, large enough to keep the
  // coefficients finite. On a scratch copy of test_campaign.cpp's stand-in (a pulverising region,
  // the truth just beyond it; not kept) ridges from 1e-2 to 1e-6 left about as many runs failing
  // (16-18 of 39 on average); at 0.1 the boundary blurs (in a scratch run of test_statistics.cpp's
  // designs with that ridge, not kept, a point 0.1 inside it got 0.6; at 1e-3 that test asserts a
  // point 0.3 inside gets above 0.99).
  constexpr double ridge = 1e-3;
  Eigen::VectorXd pen = Eigen::VectorXd::Constant(k, ridge);
  pen[0] = 0.0;
  auto objective = [&](const Eigen::VectorXd& b) {  // the negative log-likelihood plus the ridge
    const Eigen::VectorXd eta = x * b;
    double f = 0;
    for (Eigen::Index i = 0; i < eta.size(); ++i) f += std::log1p(std::exp(-std::abs(eta[i]))) + std::max(0.0, eta[i]) - y[i] * eta[i];
    return f + 0.5 * b.cwiseProduct(pen).dot(b);
  };
  Eigen::VectorXd b = Eigen::VectorXd::Zero(k);
  b[0] = std::log(double(n_ran) / double(n - n_ran));
  double f = objective(b);
  for (int iter = 0; iter < 200; ++iter) {  // Newton's method with step halving (the objective is convex)
    const Eigen::VectorXd eta = x * b;
    Eigen::VectorXd prob(eta.size()), w(eta.size());
    for (Eigen::Index i = 0; i < eta.size(); ++i) {
      prob[i] = 1.0 / (1.0 + std::exp(-eta[i]));
      w[i] = std::max(prob[i] * (1.0 - prob[i]), 1e-12);
    }
    const Eigen::VectorXd g = x.transpose() * (prob - y) + pen.cwiseProduct(b);
    Eigen::MatrixXd h = x.transpose() * w.asDiagonal() * x;
    h.diagonal() += pen;
    h.diagonal().array() += 1e-12;
    const Eigen::VectorXd step = h.ldlt().solve(g);
    double t = 1.0, f_new = objective(b - step);
    while (!(f_new <= f) && t > 1e-6) t *= 0.5, f_new = objective(b - t * step);
    if (!(f_new <= f)) break;
    b -= t * step;
    const bool converged = f - f_new < 1e-12 * (1.0 + f);
    f = f_new;
    if (converged) break;
  }
  coef_ = b;
}

double Feasibility::probability(const std::vector<double>& u) const {
  if (coef_.size() == 0) return 1.0;
  double eta = coef_[0];
  for (size_t d = 0; d < u.size(); ++d) eta += coef_[static_cast<Eigen::Index>(1 + d)] * (u[d] - 0.5);
  return 1.0 / (1.0 + std::exp(-eta));
}

}  // namespace ballast::sim::stats
