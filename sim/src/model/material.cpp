#include "ballast/sim/material.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "ballast/sim/sim_error.h"

namespace ballast::sim {
namespace {

std::string num(double x) {
  std::ostringstream s;
  s.precision(6);
  s << x;
  return s.str();
}

PairLaw law(double kv, double ks, double phi_deg) {
  return {kv, ks, phi_deg, std::tan(phi_deg * M_PI / 180.0)};
}

double series(double k1, double k2) { return k1 + k2 > 0.0 ? k1 * k2 / (k1 + k2) : 0.0; }

}  // namespace

void validate_pair_values(double kv, double ks, double phi_deg, const std::string& where) {
  // At most 1e15 N/m^3 (about a thousand times granite's E over a 3 cm rock): a stiffer contact needs a
  // time step so small that a run would not end.
  if (!(std::isfinite(kv) && kv > 0.0 && kv <= 1e15))
    throw InputError(where + ": kv: expected a positive normal volumetric stiffness of at most 1e15 N/m^3, got " + num(kv));
  if (!(std::isfinite(ks) && ks >= 0.0))
    throw InputError(where + ": ks: expected a non-negative shear stiffness in N/m, got " + num(ks));
  if (!(std::isfinite(phi_deg) && phi_deg >= 0.0 && phi_deg < 90.0))
    throw InputError(where + ": friction_deg: expected a friction angle from 0 to below 90 degrees, got " + num(phi_deg));
}

int MaterialTable::add(const Material& m, const std::string& where) {
  if (!(std::isfinite(m.density_kg_m3) && m.density_kg_m3 > 0.0))
    throw InputError(where + ": density: expected a positive density in kg/m^3, got " + num(m.density_kg_m3));
  validate_pair_values(m.kv_N_m3, m.ks_N_m, m.friction_deg, where);
  if (find(m.name) >= 0) throw InputError(where + ": material '" + m.name + "' is defined twice");
  materials_.push_back(m);
  rebuild();
  return size() - 1;
}

void MaterialTable::set_pair(int a, int b, double kv, double ks, double phi_deg, const std::string& where) {
  if (a < 0 || b < 0 || a >= size() || b >= size()) throw InputError(where + ": unknown material in pair");
  validate_pair_values(kv, ks, phi_deg, where);
  for (size_t i = 0; i < override_keys_.size(); ++i)
    if (override_keys_[i] == std::pair{std::min(a, b), std::max(a, b)}) {
      overrides_[i] = law(kv, ks, phi_deg);
      rebuild();
      return;
    }
  override_keys_.push_back({std::min(a, b), std::max(a, b)});
  overrides_.push_back(law(kv, ks, phi_deg));
  rebuild();
}

int MaterialTable::find(const std::string& name) const {
  for (int i = 0; i < size(); ++i)
    if (materials_[i].name == name) return i;
  return -1;
}

double MaterialTable::max_kv() const {
  double k = 0.0;
  for (const auto& p : pairs_) k = std::max(k, p.kv_N_m3);
  return k;
}

void MaterialTable::rebuild() {
  const size_t n = materials_.size();
  pairs_.assign(n * n, {});
  explicit_.assign(n * n, 0);
  for (size_t a = 0; a < n; ++a)
    for (size_t b = 0; b < n; ++b) {
      const auto &ma = materials_[a], &mb = materials_[b];
      pairs_[a * n + b] = law(series(ma.kv_N_m3, mb.kv_N_m3), series(ma.ks_N_m, mb.ks_N_m),
                              std::min(ma.friction_deg, mb.friction_deg));
    }
  for (size_t i = 0; i < override_keys_.size(); ++i) {
    const auto [a, b] = override_keys_[i];
    pairs_[a * n + b] = pairs_[b * n + a] = overrides_[i];
    explicit_[a * n + b] = explicit_[b * n + a] = 1;
  }
}

}  // namespace ballast::sim
