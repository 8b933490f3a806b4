#include "ballast/sim/calibrate/features.h"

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
    out.push_back({"unload_" + level_text(q), i + 1 == spec.unload_levels.size() ? "permanent" : "unloading", q});
  }
  for (double s : spec.sieves_mm) out.push_back({"psd_" + level_text(s), "psd", s});
  return out;
}

std::vector<double> curve_features(const std::vector<CurvePoint>& c, double peak_N, const FeatureSpec& spec,
                                   const std::vector<double>& passing) {
  if (c.size() < 3) throw InputError("curve features: the curve has fewer than 3 points");
  // Where the loading branch first reaches force F, interpolated between samples (NaN if never).
  auto loading_reach = [&](double F) {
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
  };
  const double seat = loading_reach(spec.seating_fraction * peak_N);
  if (!std::isfinite(seat)) throw InputError("curve features: the loading never reaches the seating force");
  std::vector<double> out;
  for (double q : spec.load_levels) {
    const double d = loading_reach(q * peak_N);
    if (!std::isfinite(d)) throw InputError("curve features: the loading never reaches " + level_text(q) + " of the peak");
    out.push_back(d - seat);
  }
  double dmax = -1e300;
  size_t first_unload = c.size();
  for (size_t i = 0; i < c.size(); ++i) {
    dmax = std::max(dmax, c[i].travel_m);
    if (c[i].unloading && first_unload == c.size()) first_unload = i;
  }
  out.push_back(dmax - seat);
  for (double q : spec.unload_levels) {
    const double F = q * peak_N;
    double d = std::nan("");
    for (size_t i = std::max<size_t>(first_unload, 1); i < c.size(); ++i)
      if (c[i].unloading && c[i].force_N <= F) {
        const CurvePoint &a = c[i - 1], &b = c[i];
        const double t = a.force_N > b.force_N ? (a.force_N - F) / (a.force_N - b.force_N) : 1.0;
        d = a.travel_m + std::clamp(t, 0.0, 1.0) * (b.travel_m - a.travel_m);
        break;
      }
    if (!std::isfinite(d))
      throw InputError("curve features: the unloading never falls to " + level_text(q) + " of the peak");
    out.push_back(d - seat);
  }
  if (!spec.sieves_mm.empty()) {
    if (passing.size() != spec.sieves_mm.size()) throw InputError("curve features: no sieve analysis for the PSD features");
    out.insert(out.end(), passing.begin(), passing.end());
  }
  return out;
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
