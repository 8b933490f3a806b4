#include "ballast/sim/calibrate/features.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "ballast/sim/sim_error.h"

namespace ballast::sim {
namespace {

std::string level_text(double q) {
  std::ostringstream o;
  o << q;
  return o.str();
}

std::string loading_phase(double q) { return q < 0.35 ? "loading_low" : q < 0.65 ? "loading_middle" : "loading_high"; }

}  // namespace

std::vector<Feature> feature_list(const FeatureSpec& spec) {
  std::vector<Feature> out;
  for (double q : spec.load_levels) out.push_back({"load_" + level_text(q), loading_phase(q), q});
  out.push_back({"max", "peak", 1.0});
  for (size_t i = 0; i < spec.unload_levels.size(); ++i) {
    const double q = spec.unload_levels[i];
    const bool last = i + 1 == spec.unload_levels.size();
    out.push_back({(last ? "unload_" : "recovery_") + level_text(q), last ? "permanent" : "unloading", q});
  }
  for (double s : spec.sieves_mm) out.push_back({"psd_" + level_text(s), "psd", s});
  return out;
}

double loading_reach(const std::vector<CurvePoint>& c, double F) {
  for (size_t i = 0; i < c.size(); ++i) {
    if (c[i].unloading) break;
    if (c[i].force_N >= F) {
      if (i == 0) return c[0].travel_m;
      const CurvePoint &a = c[i - 1], &b = c[i];
      const double t = b.force_N > a.force_N ? (F - a.force_N) / (b.force_N - a.force_N) : 1.0;
      return a.travel_m + std::clamp(t, 0.0, 1.0) * (b.travel_m - a.travel_m);
    }
  }
  return std::nan("");
}

double unloading_reach(const std::vector<CurvePoint>& c, double F) {
  size_t first_unload = c.size();
  for (size_t i = 0; i < c.size() && first_unload == c.size(); ++i)
    if (c[i].unloading) first_unload = i;
  for (size_t i = std::max<size_t>(first_unload, 1); i < c.size(); ++i)
    if (c[i].unloading && c[i].force_N <= F) {
      const CurvePoint &a = c[i - 1], &b = c[i];
      const double t = a.force_N > b.force_N ? (a.force_N - F) / (a.force_N - b.force_N) : 1.0;
      return a.travel_m + std::clamp(t, 0.0, 1.0) * (b.travel_m - a.travel_m);
    }
  return std::nan("");
}

std::vector<double> curve_features(const std::vector<CurvePoint>& c, double peak_N, const FeatureSpec& spec,
                                   const std::vector<double>& passing) {
  if (c.size() < 3) throw InputError("curve features: the curve has fewer than 3 points");
  const double seat = loading_reach(c, spec.seating_fraction * peak_N);
  if (!std::isfinite(seat)) throw InputError("curve features: the loading never reaches the seating force");
  std::vector<double> out;
  for (double q : spec.load_levels) {
    const double d = loading_reach(c, q * peak_N);
    if (!std::isfinite(d)) throw InputError("curve features: the loading never reaches " + level_text(q) + " of the peak");
    out.push_back(d - seat);
  }
  double dmax = -1e300;
  for (const auto& p : c) dmax = std::max(dmax, p.travel_m);
  out.push_back(dmax - seat);
  for (size_t k = 0; k < spec.unload_levels.size(); ++k) {
    const double q = spec.unload_levels[k];
    const double d = unloading_reach(c, q * peak_N);
    if (!std::isfinite(d))
      throw InputError("curve features: the unloading never falls to " + level_text(q) + " of the peak");
    // The recovery from the largest travel (elastic: independent of how far the pack compacted), and
    // for the lowest level the permanent set from the seating point.
    out.push_back(k + 1 == spec.unload_levels.size() ? d - seat : dmax - d);
  }
  if (!spec.sieves_mm.empty()) {
    if (passing.size() != spec.sieves_mm.size()) throw InputError("curve features: no sieve analysis for the PSD features");
    out.insert(out.end(), passing.begin(), passing.end());
  }
  return out;
}

std::vector<double> sensor_covariance(const std::vector<CurvePoint>& c, double peak_N, const FeatureSpec& spec,
                                      double force_sd_N, double displacement_sd_m, double psd_sd_percent) {
  // The local slope dF/dtravel of a branch around force F: a straight line through the samples of the
  // branch within +-2 % of the peak of F (at least its two neighbours).
  auto slope_at = [&](double F, bool unloading) {
    const double band = 0.02 * peak_N;
    double sx = 0, sy = 0, sxx = 0, sxy = 0;
    int n = 0;
    for (const auto& p : c) {
      if (p.unloading != unloading || !(std::abs(p.force_N - F) < band)) continue;
      sx += p.travel_m, sy += p.force_N, sxx += p.travel_m * p.travel_m, sxy += p.travel_m * p.force_N;
      ++n;
    }
    const double den = n * sxx - sx * sx;
    if (n < 3 || !(std::abs(den) > 0)) return std::nan("");
    return std::abs((n * sxy - sx * sy) / den);
  };
  std::vector<double> sd;
  std::vector<bool> travel;
  auto crossing_sd = [&](double F, bool unloading) {
    const double k = slope_at(F, unloading);
    const double f = std::isfinite(k) && k > 0 ? force_sd_N / k : 0.0;
    return std::sqrt(f * f + displacement_sd_m * displacement_sd_m);
  };
  const double seat_sd = crossing_sd(spec.seating_fraction * peak_N, false);
  for (double q : spec.load_levels) sd.push_back(crossing_sd(q * peak_N, false)), travel.push_back(true);
  sd.push_back(displacement_sd_m), travel.push_back(true);  // the largest travel: the sensor's own error
  for (size_t k = 0; k < spec.unload_levels.size(); ++k) {
    const bool last = k + 1 == spec.unload_levels.size();
    const double c_sd = crossing_sd(spec.unload_levels[k] * peak_N, true);
    // A recovery (max - crossing) does not move with the seating point; the max's own error adds.
    sd.push_back(last ? c_sd : std::sqrt(c_sd * c_sd + displacement_sd_m * displacement_sd_m));
    travel.push_back(last);
  }
  for (size_t i = 0; i < spec.sieves_mm.size(); ++i) sd.push_back(psd_sd_percent), travel.push_back(false);
  const size_t n = sd.size();
  std::vector<double> cov(n * n, 0.0);
  for (size_t i = 0; i < n; ++i) {
    cov[i * n + i] = sd[i] * sd[i];
    for (size_t j = 0; j < n; ++j)
      if (travel[i] && travel[j]) cov[i * n + j] += seat_sd * seat_sd;
  }
  return cov;
}

std::vector<CurvePoint> curve_points(const Recording& r) {
  std::vector<CurvePoint> out;
  out.reserve(r.samples.size());
  for (const auto& s : r.samples) out.push_back({s.displacement_m, s.force_N, s.unloading});
  return out;
}

std::vector<CurvePoint> curve_points(const LoadTestResult& t) {
  std::vector<CurvePoint> out;
  out.reserve(t.curve.size());
  for (const auto& s : t.curve) out.push_back({s.crosshead_m, s.force_N, s.phase == Phase::unload});
  return out;
}

std::vector<double> passing_at(const Psd& psd, const std::vector<double>& sieves_mm) {
  std::vector<double> out;
  for (double s : sieves_mm) {
    const auto& x = psd.sieve_mm;
    const auto& y = psd.passing_percent;
    if (s <= x.front()) {
      out.push_back(y.front());
      continue;
    }
    if (s >= x.back()) {
      out.push_back(y.back());
      continue;
    }
    size_t i = 1;
    while (x[i] < s) ++i;
    const double t = (std::log(s) - std::log(x[i - 1])) / (std::log(x[i]) - std::log(x[i - 1]));
    out.push_back(y[i - 1] + t * (y[i] - y[i - 1]));
  }
  return out;
}

}  // namespace ballast::sim
