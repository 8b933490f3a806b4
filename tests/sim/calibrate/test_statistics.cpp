// The calibration's statistics against answers known exactly: stratified designs, a response surface
// that reproduces a quadratic, a leave-one-out error that sees a missing term, correlations shrunk
// as far as the data call for, weighted quantiles, least squares in a box.
#include <catch2/catch.hpp>
#include <algorithm>
#include <cmath>

#include "ballast/sim/calibrate/statistics.h"

using namespace ballast::sim::stats;

TEST_CASE("a Latin hypercube has one point in every stratum of every axis, and is the same for the same seed", "[sim][calibrate]") {
  const Box box{{0.2, 0.0, 0.5}, {0.6, 1.0, 0.75}};
  const auto x = maximin_lhs(10, box, 42);
  REQUIRE(x.size() == 10);
  for (size_t d = 0; d < 3; ++d) {
    std::vector<int> hits(10, 0);
    for (const auto& p : x) {
      const double u = (p[d] - box.lo[d]) / (box.hi[d] - box.lo[d]);
      REQUIRE(u >= 0.0);
      REQUIRE(u < 1.0);
      ++hits[static_cast<size_t>(u * 10)];
    }
    for (int h : hits) CHECK(h == 1);
  }
  CHECK(maximin_lhs(10, box, 42) == x);
  CHECK(maximin_lhs(10, box, 43) != x);
}

TEST_CASE("Halton points fill their box evenly", "[sim][calibrate]") {
  const Box box = Box::unit(2);
  int below = 0;
  for (std::uint64_t i = 1; i <= 1000; ++i) {
    const auto p = halton(i, box, 7);
    if (p[0] < 0.5 && p[1] < 0.5) ++below;
  }
  CHECK(std::abs(below - 250) <= 10);  // a random sample would be off by about 14 (1 sd)
}

TEST_CASE("the response surface reproduces a quadratic exactly, and its leave-one-out error sees a cubic term", "[sim][calibrate]") {
  const auto x = maximin_lhs(20, Box::unit(2), 1);
  Eigen::MatrixXd y(20, 2);
  for (int i = 0; i < 20; ++i) {
    const double a = x[i][0], b = x[i][1];
    y(i, 0) = 1 + 2 * a - 3 * b + 0.5 * a * b + 4 * b * b;
    y(i, 1) = y(i, 0) + 5 * a * a * a;
  }
  Surrogate s;
  s.fit(x, y);
  CHECK(s.quadratic());
  const auto p = s.predict({0.3, 0.8});
  CHECK(p[0] == Approx(1 + 0.6 - 2.4 + 0.12 + 2.56).epsilon(1e-10));
  CHECK(s.loo_rms()[0] < 1e-10);
  CHECK(s.loo_rms()[1] > 1e-3);
  // Too few points for a quadratic: a plane.
  Surrogate lin;
  lin.fit({x.begin(), x.begin() + 6}, y.topRows(6));
  CHECK_FALSE(lin.quadratic());
}

TEST_CASE("correlations are shrunk hard when the data show none, and barely when they are strong", "[sim][calibrate]") {
  SplitMix rng(5);
  auto normal = [&] { return std::sqrt(-2 * std::log(1 - rng.uniform())) * std::cos(2 * M_PI * rng.uniform()); };
  Eigen::MatrixXd independent(8, 6), common(8, 6);
  for (int i = 0; i < 8; ++i) {
    const double z = normal();
    for (int j = 0; j < 6; ++j) {
      independent(i, j) = normal();
      common(i, j) = 2.0 * (z + 0.05 * normal());
    }
  }
  const auto a = shrunk_covariance(independent), b = shrunk_covariance(common);
  CHECK(a.intensity > 0.5);
  CHECK(b.intensity < 0.1);
  CHECK(b.cov(0, 1) / std::sqrt(b.cov(0, 0) * b.cov(1, 1)) > 0.9);
  // Variances are never shrunk.
  CHECK(a.cov(2, 2) == Approx((independent.col(2).array() - independent.col(2).mean()).square().sum() / 7));
}

TEST_CASE("the travels of one curve, correlated 0.97 between packs, keep their correlation from 16 packs, "
          "and blocks keep unrelated pairs out of the intensity", "[sim][calibrate]") {
  // A pack's travels: a common softness (heavy-tailed: one pack in a few is much softer) times each
  // level's sensitivity, plus a little of each level's own; 16 packs, as a calibration measures them.
  SplitMix rng(11);
  auto normal = [&] { return std::sqrt(-2 * std::log(1 - rng.uniform())) * std::cos(2 * M_PI * rng.uniform()); };
  const int n = 16, m = 6;
  Eigen::MatrixXd travels(n, m), with_noise(n, 2 * m);
  for (int i = 0; i < n; ++i) {
    const double soft = normal() * (rng.uniform() < 0.2 ? 2.5 : 1.0);
    for (int j = 0; j < m; ++j) travels(i, j) = (1.0 + 0.3 * j) * (soft + 0.25 * normal());
    for (int j = 0; j < m; ++j) with_noise(i, j) = travels(i, j), with_noise(i, m + j) = normal();
  }
  const auto c = shrunk_covariance(travels);
  CHECK(c.jackknife);
  CHECK(c.intensity < 0.1);
  CHECK(c.cov(0, 5) / std::sqrt(c.cov(0, 0) * c.cov(5, 5)) > 0.85);
  // Unrelated features in another block leave the intensity of the travels' block as it was; counted
  // with them (no blocks) their noisy correlations push it up.
  std::vector<int> block(2 * m, 0);
  for (int j = m; j < 2 * m; ++j) block[j] = 1;
  const auto blocked = shrunk_covariance(with_noise, block), pooled = shrunk_covariance(with_noise);
  CHECK(blocked.intensity < pooled.intensity);
  CHECK_THROWS(shrunk_covariance(with_noise, {0, 1}));
  // Calibrated: a pack left out and scored against the others' mean and shrunk covariance (x (1 + 1/15),
  // the mean's own error) has chi2 near its m degrees of freedom on average: above 0.6 m, and below
  // the 2 m that the unshrunk covariance of 15 Gaussian packs gives (Hotelling: m (N - 1) / (N - m - 2)).
  double chi2 = 0;
  for (int k = 0; k < n; ++k) {
    Eigen::MatrixXd rest(n - 1, m);
    for (int i = 0, row = 0; i < n; ++i)
      if (i != k) rest.row(row++) = travels.row(i);
    const Eigen::VectorXd r = (travels.row(k) - rest.colwise().mean()).transpose();
    const Eigen::MatrixXd s = shrunk_covariance(rest).cov * (1.0 + 1.0 / (n - 1));
    chi2 += r.dot(s.ldlt().solve(r));
  }
  chi2 /= n * m;
  CHECK(chi2 > 0.6);
  CHECK(chi2 < 2.0);
}

TEST_CASE("with no more packs than features per block the plug-in intensity is kept, larger than the jackknife's",
          "[sim][calibrate]") {
  // The same kind of travels, 8 levels: on 6 packs the block is as wide as the packs are many (the
  // sample covariance is singular within it), on 16 it is not.
  SplitMix rng(12);
  auto normal = [&] { return std::sqrt(-2 * std::log(1 - rng.uniform())) * std::cos(2 * M_PI * rng.uniform()); };
  Eigen::MatrixXd travels(16, 8);
  for (int i = 0; i < 16; ++i) {
    const double soft = normal();
    for (int j = 0; j < 8; ++j) travels(i, j) = (1.0 + 0.3 * j) * (soft + 0.25 * normal());
  }
  const auto few = shrunk_covariance(travels.topRows(6)), many = shrunk_covariance(travels);
  CHECK_FALSE(few.jackknife);
  CHECK(many.jackknife);
  // The plug-in does not see that these correlations are well determined: it shrinks more.
  CHECK(many.intensity < few.intensity);
  // Either way the result is a covariance: positive definite, the variances unshrunk.
  CHECK(few.cov.llt().info() == Eigen::Success);
  CHECK(few.cov(3, 3) == Approx((travels.col(3).head(6).array() - travels.col(3).head(6).mean()).square().sum() / 5));
}

TEST_CASE("weighted quantiles", "[sim][calibrate]") {
  CHECK(weighted_quantile({{1, 1}, {2, 1}, {3, 1}, {4, 1}}, 0.5) == 2);
  CHECK(weighted_quantile({{1, 1}, {2, 1}, {3, 1}, {4, 5}}, 0.5) == 4);
  CHECK(weighted_quantile({{3, 1}, {1, 1}}, 0.25) == 1);
}

TEST_CASE("the median: the middle value, the mean of the middle two for an even count, NaN for none", "[sim][calibrate]") {
  CHECK(median({3, 1, 2}) == 2);
  CHECK(median({4, 1, 3, 2}) == 2.5);
  CHECK(std::isnan(median({})));
}

TEST_CASE("box-constrained least squares finds the minimum a fine search of the box finds", "[sim][calibrate]") {
  SplitMix rng(11);
  auto u = [&] { return 2 * rng.uniform() - 1; };
  for (int trial = 0; trial < 40; ++trial) {
    const int k = 1 + trial % 3, m = 6;
    Eigen::MatrixXd A(m, k);
    Eigen::VectorXd r(m), lo(k), hi(k);
    for (int i = 0; i < m; ++i) {
      r[i] = 3 * u();
      for (int j = 0; j < k; ++j) A(i, j) = u();
    }
    for (int j = 0; j < k; ++j) lo[j] = -0.5 * rng.uniform(), hi[j] = 0.5 * rng.uniform();
    Eigen::VectorXd x;
    const double got = box_least_squares(A, r, lo, hi, x);
    for (int j = 0; j < k; ++j) {
      CHECK(x[j] >= lo[j] - 1e-12);
      CHECK(x[j] <= hi[j] + 1e-12);
    }
    CHECK(got == Approx((r - A * x).squaredNorm()));
    // A grid of 41 points per axis: nothing on it may be lower, and its best is within its spacing.
    double grid = std::numeric_limits<double>::infinity();
    const int steps = 40;
    const int total = k == 1 ? steps + 1 : k == 2 ? (steps + 1) * (steps + 1) : (steps + 1) * (steps + 1) * (steps + 1);
    for (int g = 0; g < total; ++g) {
      Eigen::VectorXd y(k);
      int code = g;
      for (int j = 0; j < k; ++j, code /= steps + 1) y[j] = lo[j] + (hi[j] - lo[j]) * (code % (steps + 1)) / steps;
      grid = std::min(grid, (r - A * y).squaredNorm());
    }
    CHECK(got <= grid + 1e-9);
    CHECK(got >= grid - 0.05 * (1 + grid));
  }
  // Unconstrained when the box is wide: the ordinary least-squares solution.
  Eigen::MatrixXd A(3, 2);
  A << 1, 0, 0, 1, 1, 1;
  Eigen::VectorXd r(3), lo(2), hi(2), x;
  r << 1, 2, 4;
  lo << -10, -10;
  hi << 10, 10;
  box_least_squares(A, r, lo, hi, x);
  const Eigen::VectorXd ols = A.colPivHouseholderQr().solve(r);
  CHECK(x[0] == Approx(ols[0]));
  CHECK(x[1] == Approx(ols[1]));
}

namespace {
// n samples of d correlated features (correlation rho between any two, sd 1 + 0.5 j), each drawn from a
// multivariate t with nu degrees of freedom (infinity: Gaussian): a Gaussian over sqrt(a Gamma).
Eigen::MatrixXd t_samples(SplitMix& rng, int n, int d, double rho, double nu) {
  auto normal = [&] { return std::sqrt(-2 * std::log(1 - rng.uniform())) * std::cos(2 * M_PI * rng.uniform()); };
  auto gamma_half = [&](double k) {  // Gamma(k / 2, scale 2 / k) for whole k: a chi-square over k
    double s = 0;
    for (int i = 0; i < static_cast<int>(k); ++i) s += std::pow(normal(), 2);
    return s / k;
  };
  Eigen::MatrixXd x(n, d);
  for (int i = 0; i < n; ++i) {
    const double common = normal(), tau = std::isinf(nu) ? 1.0 : gamma_half(nu);
    for (int j = 0; j < d; ++j) x(i, j) = (1.0 + 0.5 * j) * (std::sqrt(rho) * common + std::sqrt(1 - rho) * normal()) / std::sqrt(tau);
  }
  return x;
}
}  // namespace

TEST_CASE("heavy-tailed scatter: 16 packs from a t with 2 degrees of freedom are told from Gaussian ones", "[sim][calibrate]") {
  // The calibration's case: 16 packs, 8 travels of one recording, strongly correlated. Leave-one-out
  // prediction chooses nu: small for t samples, large (or the Gaussian) for Gaussian samples, and the
  // t's gain over the Gaussian (in log-likelihood of the left-out packs) is large only for the former.
  SplitMix rng(2027);
  int small_nu_t = 0, large_nu_gauss = 0, gain_t = 0, gain_gauss = 0;
  std::string table;
  const int trials = 10;
  for (int k = 0; k < trials; ++k) {
    const auto t = heavy_tailed_scatter(t_samples(rng, 16, 8, 0.8, 2.0), 0.1);
    const auto g = heavy_tailed_scatter(t_samples(rng, 16, 8, 0.8, INFINITY), 0.1);
    small_nu_t += t.nu <= 4;
    large_nu_gauss += g.nu >= 6;
    gain_t += t.loo_log_likelihood - t.gaussian_loo_log_likelihood > 8;
    gain_gauss += g.loo_log_likelihood - g.gaussian_loo_log_likelihood > 8;
    table += "t2: nu " + std::to_string(t.nu) + " gain " + std::to_string(t.loo_log_likelihood - t.gaussian_loo_log_likelihood) +
             "; gaussian: nu " + std::to_string(g.nu) + " gain " + std::to_string(g.loo_log_likelihood - g.gaussian_loo_log_likelihood) + "\n";
    CHECK(t.loo_log_likelihood >= t.gaussian_loo_log_likelihood);  // the Gaussian is one of the choices
  }
  INFO(table);
  CHECK(small_nu_t >= 8);
  CHECK(large_nu_gauss >= 8);
  CHECK(gain_t >= 8);
  CHECK(gain_gauss <= 1);
}

TEST_CASE("heavy-tailed scatter: from many Gaussian samples its scale is their covariance", "[sim][calibrate]") {
  SplitMix rng(99);
  const Eigen::MatrixXd x = t_samples(rng, 400, 4, 0.5, INFINITY);
  const auto h = heavy_tailed_scatter(x, 0.0);
  INFO("nu " << h.nu);
  CHECK(h.nu >= 12);
  const double f = std::isinf(h.nu) ? 1.0 : h.nu / (h.nu - 2.0);  // the t's covariance over its scale
  for (int j = 0; j < 4; ++j) {
    const double truth = std::pow(1.0 + 0.5 * j, 2);
    CHECK(h.scale(j, j) * f == Approx(truth).epsilon(0.2));
    CHECK(h.mean[j] == Approx(0.0).margin(0.25 * (1.0 + 0.5 * j)));
  }
  CHECK(h.scale(0, 3) * f / std::sqrt(h.scale(0, 0) * h.scale(3, 3) * f * f) == Approx(0.5).margin(0.1));
  CHECK_THROWS(heavy_tailed_scatter(Eigen::MatrixXd::Zero(3, 2), 0.0));
}

TEST_CASE("feasibility: the boundary learnt from runs separates those that ran from those that failed, and "
          "misclassifies less of the cube than the nearest run point does",
          "[sim][calibrate]") {
  // 20 points of a Latin hypercube in 3 dimensions (six designs); runs fail where u0 > 0.6, whatever
  // u1 and u2 are. A nearest-neighbour rule is blurred by the two coordinates that do not matter.
  for (std::uint64_t seed : {7, 8, 9, 10, 11, 12}) {
    const auto u = maximin_lhs(20, Box::unit(3), seed);
    std::vector<bool> ran;
    for (const auto& x : u) ran.push_back(x[0] <= 0.6);
    const Feasibility f(u, ran);
    REQUIRE(f.constrains());
    for (size_t i = 0; i < u.size(); ++i) CHECK(f.feasible(u[i]) == ran[i]);  // every run point as it ran
    CHECK(f.probability({0.3, 0.5, 0.5}) > 0.99);
    CHECK(f.probability({0.9, 0.5, 0.5}) < 0.01);
    size_t wrong = 0, wrong_nearest = 0;
    const size_t n = 4096;
    for (size_t i = 1; i <= n; ++i) {
      const auto x = halton(i, Box::unit(3), 3);
      const bool truth = x[0] <= 0.6;
      wrong += f.feasible(x) != truth;
      double to_ran = 1e9, to_failed = 1e9;
      for (size_t k = 0; k < u.size(); ++k) {
        double d2 = 0;
        for (int d = 0; d < 3; ++d) d2 += (x[d] - u[k][d]) * (x[d] - u[k][d]);
        double& nearest = ran[k] ? to_ran : to_failed;
        nearest = std::min(nearest, d2);
      }
      wrong_nearest += (to_ran <= to_failed) != truth;
    }
    INFO("design seed " << seed << ": misclassified " << double(wrong) / n << " of the cube, nearest run point " << double(wrong_nearest) / n);
    CHECK(double(wrong) / n < 0.1);   // 3-9 % over these designs
    CHECK(wrong < wrong_nearest);     // 8-12 %
  }
  // With no failure everything is feasible; with no success nothing is known, and everything is too.
  const auto u = maximin_lhs(20, Box::unit(3), 7);
  const Feasibility all_ran(u, std::vector<bool>(u.size(), true)), none_ran(u, std::vector<bool>(u.size(), false));
  CHECK_FALSE(all_ran.constrains());
  CHECK_FALSE(none_ran.constrains());
  CHECK(all_ran.feasible({0.9, 0.9, 0.9}));
  CHECK(none_ran.feasible({0.9, 0.9, 0.9}));
}
