#include "ballast/sim/analysis/curves.h"

#include <algorithm>
#include <cmath>

#include "ballast/sim/sim_error.h"

namespace ballast::sim {

Branch loading_branch(const std::vector<CurveSample>& curve, double seating_force_N, bool crosshead) {
  Branch b;
  bool seated = false;
  for (const CurveSample& s : curve) {
    const double d = crosshead ? s.crosshead_m : s.plate_m;
    const bool load = s.phase == Phase::load;
    if (!seated && load && s.force_N >= seating_force_N) {
      seated = true;
      b.seat_m = d;
    }
    b.all_d.push_back(d);
    b.all_f.push_back(s.force_N);
    if (seated && load) {
      b.d.push_back(d - b.seat_m);
      b.f.push_back(s.force_N);
    }
  }
  if (b.d.size() < 2) throw InputError("the loading branch never reaches the seating load");
  for (double& d : b.all_d) d -= b.seat_m;
  b.range_m = b.d.back();
  return b;
}

double force_at(const Branch& b, double x) {
  const auto it = std::lower_bound(b.d.begin(), b.d.end(), x);
  if (it == b.d.begin()) return b.f.front();
  if (it == b.d.end()) return b.f.back();
  const size_t i = static_cast<size_t>(it - b.d.begin());
  const double t = (x - b.d[i - 1]) / std::max(b.d[i] - b.d[i - 1], 1e-300);
  return b.f[i - 1] + t * (b.f[i] - b.f[i - 1]);
}

double rms_difference(const Branch& a, const Branch& b, double range, int points) {
  double sum = 0.0;
  for (int j = 0; j < points; ++j) {
    const double x = range * j / (points - 1);
    const double e = force_at(a, x) - force_at(b, x);
    sum += e * e;
  }
  return std::sqrt(sum / points);
}

MeanSd mean_sd(const std::vector<double>& v) {
  MeanSd m;
  if (v.empty()) return m;
  for (double x : v) m.mean += x;
  m.mean /= static_cast<double>(v.size());
  for (double x : v) m.sd += (x - m.mean) * (x - m.mean);
  m.sd = v.size() > 1 ? std::sqrt(m.sd / static_cast<double>(v.size() - 1)) : 0.0;
  return m;
}

}  // namespace ballast::sim
