// Two-sample statistics against published values and independent computations: Student-t
// confidence intervals, the Kolmogorov–Smirnov test (exact and asymptotic), the k-sample
// Anderson–Darling test (Scholz & Stephens 1987), Wasserstein and CDF-L2 distances.
#include <catch2/catch.hpp>
#include <cmath>
#include <numeric>

#include "ballast/shape/shape_stats/shape_statistics.h"
#include "ballast/shape/shape_stats/two_sample_tests.h"

using namespace ballast;

namespace {

// Fixed samples used for the scipy reference values below (scipy 1.10.1, Debian 12 python3-scipy).
const std::vector<double> kA = {0.61,  0.29, 0.06, 0.59, -1.73, -0.74, 0.51, -0.56, 0.39,  1.64, 0.05, -0.06, 0.64,
                                -0.82, 0.37, 1.77, 1.09, -1.28, 2.36,  1.31, 1.05,  -0.32, -0.4, 1.06, -2.47};
const std::vector<double> kB = {2.2,  1.66, 1.38, 0.2,  0.36,  0,     0.96, 1.56, 0.44, 1.5,
                                -0.3, 0.66, 2.31, 3.29, -0.27, -0.37, 0.38, 0.7,  0.52, -0.72};
// Integer samples with ties.
const std::vector<double> kC = {1, 2, 2, 3, 5, 8};
const std::vector<double> kD = {2, 3, 3, 4, 6, 6, 7};

}  // namespace

TEST_CASE("stats: mean confidence interval uses Student's t", "[stats]") {
  const std::vector<double> x = {1, 2, 3, 4, 5};
  const MeanCI m = mean_ci(x);
  CHECK(m.n == 5);
  CHECK(m.mean == Approx(3.0).epsilon(1e-15));
  CHECK(m.sd == Approx(std::sqrt(2.5)).epsilon(1e-14));
  // t_{0.975, 4} = 2.7764451051977987 (tables: 2.776; scipy.stats.t.ppf(0.975, 4)).
  CHECK(m.half_width == Approx(2.7764451051977987 * std::sqrt(2.5) / std::sqrt(5.0)).epsilon(1e-12));
  // t_{0.95, 4} = 2.1318467863266495 by the closed form for 4 degrees of freedom, a = 4p(1-p),
  // t = 2 sqrt(cos(acos(sqrt(a))/3)/sqrt(a) - 1) (tables: 2.132; scipy's t.ppf is 5e-9 off here).
  const MeanCI m90 = mean_ci(x, 0.90);
  CHECK(m90.half_width == Approx(2.1318467863266495 * std::sqrt(2.5) / std::sqrt(5.0)).epsilon(1e-13));
  const std::vector<double> one = {4.0};
  CHECK(std::isinf(mean_ci(one).half_width));
  CHECK(std::isnan(mean_ci(std::vector<double>{}).mean));
  CHECK_THROWS_AS(mean_ci(x, 1.0), std::invalid_argument);
}

TEST_CASE("stats: Kolmogorov distribution tail matches its tabulated quantiles", "[stats]") {
  // Critical values of the limit distribution: 1.3581 at 5 %, 1.6276 at 1 % (Smirnov 1948 tables).
  CHECK(kolmogorov_tail(1.3580986393225505) == Approx(0.05).epsilon(1e-9));
  CHECK(kolmogorov_tail(1.627624) == Approx(0.01).epsilon(1e-5));
  CHECK(kolmogorov_tail(0.0) == 1.0);
  // scipy.stats.kstwobign.sf at 0.3, 0.8, 1.2 (both of our series are used: below and above 1).
  CHECK(kolmogorov_tail(0.3) == Approx(0.9999906941986655).epsilon(1e-12));
  CHECK(kolmogorov_tail(0.8) == Approx(0.5441424115741981).epsilon(1e-12));
  CHECK(kolmogorov_tail(1.2) == Approx(0.11224966667072497).epsilon(1e-12));
  CHECK(kolmogorov_tail(0.999999) == Approx(kolmogorov_tail(1.000001)).epsilon(1e-5));
}

TEST_CASE("stats: Kolmogorov-Smirnov test against scipy and against enumeration", "[stats]") {
  SECTION("scipy.stats.ks_2samp(kA, kB, method='exact'): D = 0.23, p = 0.5286364448145011") {
    const KsResult r = ks_test(kA, kB);
    CHECK(r.exact);
    CHECK(r.d == Approx(0.23).epsilon(1e-14));
    CHECK(r.p == Approx(0.5286364448145011).epsilon(1e-9));
  }
  SECTION("with ties, scipy's exact p (continuous null): D = 0.35714285714285715, p = 0.7115384615384616") {
    const KsResult r = ks_test(kC, kD);
    CHECK(r.d == Approx(0.35714285714285715).epsilon(1e-14));
    CHECK(r.p == Approx(0.7115384615384616).epsilon(1e-9));
  }
  SECTION("exact p equals the share of all C(11,5) relabellings with D at least as large") {
    const std::vector<double> pooled = {0.3, 1.1, 1.7, 2.2, 2.9, 3.3, 4.0, 4.4, 5.1, 5.6, 6.2};
    const std::vector<double> a = {0.3, 1.7, 2.2, 4.0, 6.2};
    std::vector<double> b;
    for (double x : pooled)
      if (std::find(a.begin(), a.end(), x) == a.end()) b.push_back(x);
    const double d_obs = ks_distance(a, b);
    int at_least = 0, total = 0;
    for (int mask = 0; mask < (1 << 11); ++mask) {
      if (__builtin_popcount(mask) != 5) continue;
      std::vector<double> x, y;
      for (int i = 0; i < 11; ++i) (mask >> i & 1 ? x : y).push_back(pooled[i]);
      ++total;
      at_least += ks_distance(x, y) >= d_obs - 1e-12;
    }
    REQUIRE(total == 462);
    CHECK(ks_test(a, b).p == Approx(static_cast<double>(at_least) / total).epsilon(1e-12));
  }
  SECTION("identical samples: D = 0, p = 1; disjoint: D = 1, tiny p") {
    CHECK(ks_test(kA, kA).d == 0.0);
    CHECK(ks_test(kA, kA).p == 1.0);
    const std::vector<double> lo = {1, 2, 3, 4, 5, 6}, hi = {7, 8, 9, 10, 11, 12};
    const KsResult r = ks_test(lo, hi);
    CHECK(r.d == 1.0);
    CHECK(r.p == Approx(2.0 / 924.0).epsilon(1e-12));  // two of C(12,6) orderings separate completely
  }
  SECTION("asymptotic p agrees with the exact one on moderate samples") {
    std::vector<double> a, b;
    for (int i = 0; i < 300; ++i) a.push_back(std::sin(i * 1.3) + 0.05 * i / 300.0);
    for (int i = 0; i < 280; ++i) b.push_back(std::sin(i * 1.7 + 0.4) + 0.15);
    const KsResult exact = ks_test(a, b), asymptotic = ks_test(a, b, 0.0);
    CHECK(exact.exact);
    CHECK_FALSE(asymptotic.exact);
    CHECK(exact.d == asymptotic.d);
    CHECK(std::abs(exact.p - asymptotic.p) < 0.01);
    CHECK(exact.p < 0.2);
  }
  CHECK_THROWS_AS(ks_test(kA, std::vector<double>{}), std::invalid_argument);
}

TEST_CASE("stats: Anderson-Darling k-sample test reproduces Scholz & Stephens' example", "[stats]") {
  // Scholz & Stephens (1987), section 5: smoothness of paper measured by four laboratories (Lehmann 1975).
  // Published: sigma_N = 1.2038, standardised T = 4.449 (A2kN) and 4.480 (A2akN), p about 0.002.
  // scipy.stats.anderson_ksamp: 4.479780627135335 (p 0.0022254423109335946, midrank) and
  // 4.449262232403134 (midrank=False).
  const std::vector<std::vector<double>> labs = {{38.7, 41.5, 43.8, 44.5, 45.5, 46.0, 47.7, 58.0},
                                                 {39.2, 39.3, 39.7, 41.4, 41.8, 42.9, 43.3, 45.8},
                                                 {34.0, 35.0, 39.0, 40.0, 43.0, 43.0, 44.0, 45.0},
                                                 {34.0, 34.8, 34.8, 35.4, 37.2, 37.8, 41.2, 42.8}};
  const AdResult r = anderson_darling_ksample(labs);
  const double sigma = (r.a2akn - 3.0) / r.t;
  CHECK(sigma == Approx(1.2038).epsilon(1e-4));
  CHECK(r.t == Approx(4.479780627135335).epsilon(1e-10));
  CHECK((r.a2kn - 3.0) / sigma == Approx(4.449262232403134).epsilon(1e-10));
  CHECK(r.a2akn == Approx(8.3926).epsilon(1e-4));
  CHECK(r.a2kn == Approx(8.3559).epsilon(1e-4));
  CHECK_FALSE(r.p_clipped);
  CHECK(r.p == Approx(0.0022254423109335946).epsilon(1e-8));
}

TEST_CASE("stats: Anderson-Darling two-sample values against scipy", "[stats]") {
  SECTION("continuous samples: T = 0.7091310826486815, p = 0.16803485417504266") {
    const AdResult r = anderson_darling_ksample({kA, kB});
    CHECK(r.t == Approx(0.7091310826486815).epsilon(1e-10));
    CHECK(r.p == Approx(0.16803485417504266).epsilon(1e-8));
  }
  SECTION("ties: T = 0.18906860039879345 (midrank), -0.14653569585172144 (right-continuous); p capped at 0.25") {
    const AdResult r = anderson_darling_ksample({kC, kD});
    CHECK(r.t == Approx(0.18906860039879345).epsilon(1e-10));
    CHECK((r.a2kn - 1.0) / ((r.a2akn - 1.0) / r.t) == Approx(-0.14653569585172144).epsilon(1e-9));
    CHECK(r.p_clipped);
    CHECK(r.p == 0.25);
  }
  SECTION("a clear shift is flagged with p floored at 0.001") {
    std::vector<double> a, b;
    for (int i = 0; i < 200; ++i) a.push_back(std::sin(i * 1.3)), b.push_back(std::sin(i * 1.7) + 0.6);
    const AdResult r = anderson_darling_ksample({a, b});
    CHECK(r.p_clipped);
    CHECK(r.p == 0.001);
  }
  CHECK_THROWS_AS(anderson_darling_ksample({kA}), std::invalid_argument);
  CHECK_THROWS_AS(anderson_darling_ksample({kA, {}}), std::invalid_argument);
  CHECK_THROWS_AS(anderson_darling_ksample({{1, 1, 1}, {1, 1}}), std::invalid_argument);
}

TEST_CASE("stats: Wasserstein and CDF-L2 distances", "[stats]") {
  // scipy.stats.wasserstein_distance(kA, kB) = 0.6066; (kC, kD) = 1.3095238095238093.
  CHECK(wasserstein_distance(kA, kB) == Approx(0.6066).epsilon(1e-12));
  CHECK(wasserstein_distance(kC, kD) == Approx(1.3095238095238093).epsilon(1e-12));
  // By hand: {0, 1} vs {0.5, 1.5}: |F_a - F_b| is 1/2 on [0, 0.5) and [1, 1.5), 0 between.
  const std::vector<double> a = {0, 1}, b = {0.5, 1.5};
  CHECK(wasserstein_distance(a, b) == Approx(0.5).epsilon(1e-15));
  CHECK(cdf_l2_distance(a, b) == Approx(0.5).epsilon(1e-15));
  // A shift by c moves the Wasserstein distance by exactly c.
  std::vector<double> shifted = kA;
  for (double& x : shifted) x += 0.25;
  CHECK(wasserstein_distance(kA, shifted) == Approx(0.25).epsilon(1e-12));
  CHECK(wasserstein_distance(kA, kA) == 0.0);
  CHECK(cdf_l2_distance(kA, kA) == 0.0);
  CHECK_THROWS_AS(wasserstein_distance(kA, std::vector<double>{}), std::invalid_argument);
}
