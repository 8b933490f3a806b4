#include "ballast/shape/shape_stats/two_sample_tests.h"

#include <Eigen/Dense>
#include <algorithm>
#include <boost/math/distributions/students_t.hpp>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "ballast/shape/shape_stats/shape_statistics.h"

namespace ballast {

MeanCI mean_ci(std::span<const double> x, double confidence) {
  if (!(confidence > 0.0 && confidence < 1.0)) throw std::invalid_argument("mean_ci: confidence must be in (0, 1)");
  MeanCI r;
  r.n = x.size();
  r.confidence = confidence;
  if (x.empty()) {
    r.mean = r.sd = r.half_width = std::numeric_limits<double>::quiet_NaN();
    return r;
  }
  // Two passes (the second about the mean) keep the variance accurate for tightly clustered values.
  double sum = 0.0;
  for (double v : x) sum += v;
  r.mean = sum / static_cast<double>(x.size());
  if (x.size() < 2) {
    r.sd = 0.0;
    r.half_width = std::numeric_limits<double>::infinity();
    return r;
  }
  double ss = 0.0;
  for (double v : x) ss += (v - r.mean) * (v - r.mean);
  r.sd = std::sqrt(ss / static_cast<double>(x.size() - 1));
  const boost::math::students_t t(static_cast<double>(x.size() - 1));
  r.half_width = boost::math::quantile(t, 0.5 + 0.5 * confidence) * r.sd / std::sqrt(static_cast<double>(x.size()));
  return r;
}

double kolmogorov_tail(double lambda) {
  if (!(lambda > 0.0)) return 1.0;
  if (lambda < 1.0) {
    // The theta-function form converges fast for small lambda: 1 - Q = sqrt(2 pi)/lambda sum exp(-(2k-1)^2 pi^2 / (8
    // lambda^2)).
    double s = 0.0;
    for (int k = 1; k <= 20; ++k) {
      const double t = (2 * k - 1) * M_PI / lambda;
      s += std::exp(-t * t / 8.0);
    }
    return std::clamp(1.0 - std::sqrt(2.0 * M_PI) / lambda * s, 0.0, 1.0);
  }
  double s = 0.0;
  for (int k = 1; k <= 100; ++k) {
    const double term = std::exp(-2.0 * k * k * lambda * lambda);
    s += (k % 2 ? 1.0 : -1.0) * term;
    if (term < 1e-300) break;
  }
  return std::clamp(2.0 * s, 0.0, 1.0);
}

namespace {

std::vector<double> sorted_copy(std::span<const double> x, const char* what) {
  std::vector<double> s(x.begin(), x.end());
  for (double v : s)
    if (!std::isfinite(v)) throw std::invalid_argument(std::string(what) + ": a sample holds a NaN or infinite value");
  if (!std::is_sorted(s.begin(), s.end())) std::sort(s.begin(), s.end());  // callers often pass sorted samples
  return s;
}

// P(D < d) for samples of sizes m and n without ties, where d = d_int / (m n): the fraction of the
// C(m+n, m) equally likely lattice paths from (0,0) to (m,n) that keep |i n - j m| < d_int. Row by row;
// u(i,j) is the fraction of paths into (i,j) that stayed inside, so u(i,j) = (i u(i-1,j) + j u(i,j-1)) / (i+j).
double ks_exact_cdf(long long m, long long n, long long d_int) {
  std::vector<double> u(n + 1, 0.0);
  u[0] = 1.0;
  for (long long j = 1; j <= n; ++j) u[j] = (j * m < d_int) ? u[j - 1] : 0.0;
  for (long long i = 1; i <= m; ++i) {
    u[0] = (i * n < d_int) ? u[0] : 0.0;
    for (long long j = 1; j <= n; ++j) {
      const long long diff = i * n - j * m;
      u[j] = (diff < d_int && -diff < d_int)
                 ? (static_cast<double>(i) * u[j] + static_cast<double>(j) * u[j - 1]) / static_cast<double>(i + j)
                 : 0.0;
    }
  }
  return u[n];
}

}  // namespace

KsResult ks_test(std::span<const double> a, std::span<const double> b, double exact_limit) {
  if (a.empty() || b.empty()) throw std::invalid_argument("Kolmogorov-Smirnov test: a sample is empty");
  std::vector<double> sa = sorted_copy(a, "Kolmogorov-Smirnov test"), sb = sorted_copy(b, "Kolmogorov-Smirnov test");
  KsResult r;
  r.d = ks_distance(sa, sb);
  const double m = static_cast<double>(sa.size()), n = static_cast<double>(sb.size());
  if (m * n <= exact_limit) {
    r.exact = true;
    // D is |i/m - j/n| for integers i, j, so D m n is an integer up to rounding.
    const long long d_int = std::llround(r.d * m * n);
    r.p = d_int == 0 ? 1.0 : std::clamp(1.0 - ks_exact_cdf(sa.size(), sb.size(), d_int), 0.0, 1.0);
  } else {
    const double en = std::sqrt(m * n / (m + n));
    r.p = kolmogorov_tail((en + 0.12 + 0.11 / en) * r.d);
  }
  return r;
}

AdResult anderson_darling_ksample(const std::vector<std::vector<double>>& samples) {
  const size_t k = samples.size();
  if (k < 2) throw std::invalid_argument("Anderson-Darling k-sample test: needs at least 2 samples");
  struct Obs {
    double x;
    size_t sample;
  };
  std::vector<Obs> pooled;
  std::vector<double> n(k);
  for (size_t i = 0; i < k; ++i) {
    if (samples[i].empty()) throw std::invalid_argument("Anderson-Darling k-sample test: a sample is empty");
    n[i] = static_cast<double>(samples[i].size());
    for (double x : samples[i]) {
      if (!std::isfinite(x))
        throw std::invalid_argument("Anderson-Darling k-sample test: a sample holds a NaN or infinite value");
      pooled.push_back({x, i});
    }
  }
  // Sorted samples (as compare_statistic passes them) merge in linear time; otherwise sort. A stable
  // order is not needed: ties are counted per sample.
  const auto by_value = [](const Obs& p, const Obs& q) { return p.x < q.x; };
  bool all_sorted = true;
  for (const auto& smp : samples) all_sorted = all_sorted && std::is_sorted(smp.begin(), smp.end());
  if (all_sorted) {
    size_t begin = 0;
    for (size_t i = 0; i < k; ++i) {
      const size_t middle = begin, end = begin + samples[i].size();
      std::inplace_merge(pooled.begin(), pooled.begin() + static_cast<long>(middle), pooled.begin() + static_cast<long>(end), by_value);
      begin = end;
    }
  } else {
    std::sort(pooled.begin(), pooled.end(), by_value);
  }
  const double N = static_cast<double>(pooled.size());
  if (pooled.front().x == pooled.back().x)
    throw std::invalid_argument("Anderson-Darling k-sample test: all values are equal");
  if (pooled.size() < 4) throw std::invalid_argument("Anderson-Darling k-sample test: needs at least 4 values in all");

  // Sweep the distinct values z_j: l_j copies in all, f_ij of them in sample i.
  std::vector<double> below(k, 0.0), f(k, 0.0), sum_akn(k, 0.0), sum_kn(k, 0.0);
  double B_below = 0.0;
  for (size_t s = 0; s < pooled.size();) {
    size_t e = s;
    std::fill(f.begin(), f.end(), 0.0);
    while (e < pooled.size() && pooled[e].x == pooled[s].x) f[pooled[e++].sample] += 1.0;
    const double l = static_cast<double>(e - s);
    // Midrank version (eq. 7): M_aij = below + f_ij / 2, B_aj = B_below + l_j / 2.
    const double Ba = B_below + 0.5 * l;
    const double denom_a = Ba * (N - Ba) - N * l / 4.0;
    // Right-continuous version (eq. 6), over j < L only: M_ij = below + f_ij, B_j = B_below + l_j.
    const double B = B_below + l;
    for (size_t i = 0; i < k; ++i) {
      const double Ma = below[i] + 0.5 * f[i];
      if (denom_a > 0.0) sum_akn[i] += l * (N * Ma - n[i] * Ba) * (N * Ma - n[i] * Ba) / denom_a;
      const double M = below[i] + f[i];
      if (e < pooled.size()) sum_kn[i] += l * (N * M - n[i] * B) * (N * M - n[i] * B) / (B * (N - B));
      below[i] = M;
    }
    B_below = B;
    s = e;
  }
  AdResult r;
  for (size_t i = 0; i < k; ++i) {
    r.a2akn += sum_akn[i] / n[i];
    r.a2kn += sum_kn[i] / n[i];
  }
  r.a2akn *= (N - 1.0) / (N * N);
  r.a2kn /= N;

  // Variance of A2kN under the null (Scholz & Stephens eq. 4).
  double H = 0.0;
  for (double ni : n) H += 1.0 / ni;
  const long long Ni = static_cast<long long>(pooled.size());
  double h = 0.0;  // sum_{i=1}^{N-1} 1/i
  for (long long i = 1; i < Ni; ++i) h += 1.0 / static_cast<double>(i);
  double g = 0.0;  // sum_{i=1}^{N-2} sum_{j=i+1}^{N-1} 1 / ((N - i) j) = sum_i (h - h_i) / (N - i)
  double h_i = 0.0;
  for (long long i = 1; i <= Ni - 2; ++i) {
    h_i += 1.0 / static_cast<double>(i);
    g += (h - h_i) / static_cast<double>(Ni - i);
  }
  const double kk = static_cast<double>(k);
  const double a = (4 * g - 6) * (kk - 1) + (10 - 6 * g) * H;
  const double b = (2 * g - 4) * kk * kk + 8 * h * kk + (2 * g - 14 * h - 4) * H - 8 * h + 4 * g - 6;
  const double c = (6 * h + 2 * g - 2) * kk * kk + (4 * h - 4 * g + 6) * kk + (2 * h - 6) * H + 4 * h;
  const double d = (2 * h + 6) * kk * kk - 4 * h * kk;
  const double var = (((a * N + b) * N + c) * N + d) / ((N - 1) * (N - 2) * (N - 3));
  const double m = kk - 1.0;
  r.t = (r.a2akn - m) / std::sqrt(var);

  // Critical values t_m(alpha) (Scholz & Stephens Table 1 fit, extended to 0.5 % and 0.1 %), and a
  // least-squares quadratic of log(alpha) in t through them.
  static constexpr double kAlpha[7] = {0.25, 0.1, 0.05, 0.025, 0.01, 0.005, 0.001};
  static constexpr double kB0[7] = {0.675, 1.281, 1.645, 1.96, 2.326, 2.573, 3.085};
  static constexpr double kB1[7] = {-0.245, 0.25, 0.678, 1.149, 1.822, 2.364, 3.615};
  static constexpr double kB2[7] = {-0.105, -0.305, -0.362, -0.391, -0.396, -0.345, -0.154};
  Eigen::Matrix<double, 7, 3> X;
  Eigen::Matrix<double, 7, 1> y;
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (int q = 0; q < 7; ++q) {
    const double crit = kB0[q] + kB1[q] / std::sqrt(m) + kB2[q] / m;
    lo = std::min(lo, crit), hi = std::max(hi, crit);
    X(q, 0) = crit * crit, X(q, 1) = crit, X(q, 2) = 1.0;
    y(q) = std::log(kAlpha[q]);
  }
  if (r.t < lo) {
    r.p = 0.25, r.p_clipped = true;
  } else if (r.t > hi) {
    r.p = 0.001, r.p_clipped = true;
  } else {
    const Eigen::Vector3d coef = X.colPivHouseholderQr().solve(y);
    r.p = std::exp((coef(0) * r.t + coef(1)) * r.t + coef(2));
  }
  return r;
}

namespace {

// Integral of phi(|F_a - F_b|) dx over the merged steps of the two empirical CDFs.
template <class Phi>
double cdf_integral(std::span<const double> a, std::span<const double> b, Phi phi, const char* what) {
  if (a.empty() || b.empty()) throw std::invalid_argument(std::string(what) + ": a sample is empty");
  const std::vector<double> sa = sorted_copy(a, what), sb = sorted_copy(b, what);
  const double na = static_cast<double>(sa.size()), nb = static_cast<double>(sb.size());
  size_t i = 0, j = 0;
  double sum = 0.0;
  double x = std::min(sa.front(), sb.front());
  while (i < sa.size() || j < sb.size()) {
    while (i < sa.size() && sa[i] == x) ++i;
    while (j < sb.size() && sb[j] == x) ++j;
    const double next = std::min(i < sa.size() ? sa[i] : std::numeric_limits<double>::infinity(),
                                 j < sb.size() ? sb[j] : std::numeric_limits<double>::infinity());
    if (!std::isfinite(next)) break;
    sum += phi(std::abs(static_cast<double>(i) / na - static_cast<double>(j) / nb)) * (next - x);
    x = next;
  }
  return sum;
}

}  // namespace

double wasserstein_distance(std::span<const double> a, std::span<const double> b) {
  return cdf_integral(
      a, b, [](double d) { return d; }, "Wasserstein distance");
}

double cdf_l2_distance(std::span<const double> a, std::span<const double> b) {
  return std::sqrt(cdf_integral(
      a, b, [](double d) { return d * d; }, "CDF L2 distance"));
}

}  // namespace ballast
