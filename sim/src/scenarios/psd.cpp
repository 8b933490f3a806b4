#include "ballast/sim/scenarios/psd.h"

#include "ballast/shape/shape_stats/sieve_size.h"

namespace ballast::sim {

const std::vector<double>& standard_sieves_mm() {
  static const std::vector<double> s{0.063, 0.125, 0.25, 0.5, 1, 2, 4, 5.6, 8, 11.2, 16, 22, 22.4, 31.5, 32, 40, 45, 63};
  return s;
}

Psd sieve_analysis(const World& w, const std::vector<double>& sieves_mm) {
  std::vector<double> size_m, mass_kg;
  Psd p;
  p.sieve_mm = sieves_mm;
  for (const Body& b : w.bodies)
    if (b.dynamic()) {
      size_m.push_back(sieve_size_m(b.shape->local));
      mass_kg.push_back(b.mass_kg);
      p.mass_kg += b.mass_kg;
    }
  p.rocks = static_cast<int>(size_m.size());
  for (double ap : sieves_mm) {
    double m = 0.0;
    for (std::size_t i = 0; i < size_m.size(); ++i)
      if (size_m[i] < 1e-3 * ap) m += mass_kg[i];
    p.passing_percent.push_back(p.mass_kg > 0 ? 100.0 * m / p.mass_kg : 0.0);
  }
  return p;
}

}  // namespace ballast::sim
