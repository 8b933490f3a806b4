// Two-sample statistics for comparing a quantity between two shape sets: the mean with a confidence
// interval, the Kolmogorov–Smirnov and Anderson–Darling tests with p-values, and two distances between
// the empirical CDFs. Every function takes the raw samples (any order) and sorts copies.
// Definitions and references are in docs/stats.md.
#pragma once
#include <span>
#include <string>
#include <vector>

namespace ballast {

// Mean ± t_{(1+c)/2, n-1} s / sqrt(n) with s the sample standard deviation (n - 1 in the denominator).
// n = 1 gives an infinite half-width; n = 0 gives NaN mean.
struct MeanCI {
  size_t n = 0;
  double mean = 0.0, sd = 0.0, half_width = 0.0;
  double confidence = 0.95;
};
MeanCI mean_ci(std::span<const double> x, double confidence = 0.95);

// Two-sided two-sample Kolmogorov–Smirnov test. D = sup |F_a - F_b| (ks_distance). The p-value
// P(D >= d) under the null of one continuous distribution is exact (lattice-path count,
// Hodges 1957) when n_a * n_b <= exact_limit, otherwise the Kolmogorov limit with Stephens' (1970)
// small-sample correction: Q((sqrt(n_e) + 0.12 + 0.11 / sqrt(n_e)) D), n_e = n_a n_b / (n_a + n_b).
// With ties (counts) the continuous-null p-value is conservative. Errors: an empty sample.
struct KsResult {
  double d = 0.0, p = 1.0;
  bool exact = false;
};
KsResult ks_test(std::span<const double> a, std::span<const double> b, double exact_limit = 1e7);
// Q(lambda) = 2 sum_{k>=1} (-1)^(k-1) exp(-2 k^2 lambda^2): the Kolmogorov distribution's tail.
double kolmogorov_tail(double lambda);

// k-sample Anderson–Darling test of Scholz & Stephens (1987). a2akn: the midrank version A2akN
// (their eq. 7, right for ties); a2kn: A2kN (eq. 6). t: (A2akN - (k - 1)) / sigma_N (their eq. 3-4
// variance); p: the significance level interpolated from the critical values t_m(alpha) = b0 + b1/sqrt(m)
// + b2/m, m = k - 1 (their Table 1, with the 0.5 % and 0.1 % rows scipy adds), by a quadratic in
// log(alpha), and clipped to [0.001, 0.25] (p_clipped says so). Errors: fewer than 2 samples, an
// empty sample, or all values equal.
struct AdResult {
  double a2akn = 0.0, a2kn = 0.0, t = 0.0, p = 1.0;
  bool p_clipped = false;
};
AdResult anderson_darling_ksample(const std::vector<std::vector<double>>& samples);

// Wasserstein-1 distance: integral of |F_a(x) - F_b(x)| dx, in the unit of x. Errors: an empty sample.
double wasserstein_distance(std::span<const double> a, std::span<const double> b);
// L2 distance between the CDFs: sqrt(integral (F_a(x) - F_b(x))^2 dx), in sqrt(unit of x).
double cdf_l2_distance(std::span<const double> a, std::span<const double> b);

}  // namespace ballast
