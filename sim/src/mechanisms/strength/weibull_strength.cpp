// Weibull-distributed strength (Lim, McDowell and Collop 2004 for ballast; Gladky and Kuna 2017 in
// DEM): P_f = 1 − exp(−(V/V_0)(σ/σ_0)^m). Each rock draws its quantile u in [0, 1) from its id and
// the run's strength seed (so the draw survives restarts and does not depend on the order of checks)
// and breaks when P_f(σ_vM) >= u, i.e. when σ_vM >= σ_0 ((V_0/V) ln(1/(1−u)))^(1/m). Larger rocks are
// weaker on average, by (V_0/V)^(1/m).
#include <cmath>

#include "../entries.h"

namespace ballast::sim {
namespace {

double unit_hash(std::uint64_t seed, std::uint64_t id) {  // splitmix64 -> [0, 1)
  std::uint64_t z = seed * 0x9e3779b97f4a7c15ull + id + 0x632be59bd9b4e019ull;
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
  z ^= z >> 31;
  return static_cast<double>(z >> 11) * 0x1.0p-53;
}

class WeibullStrength final : public StrengthLaw {
 public:
  WeibullStrength(double sigma0, double V0, double m, std::uint64_t seed) : sigma0_(sigma0), V0_(V0), m_(m), seed_(seed) {}
  const char* name() const override { return "weibull"; }
  double strength_Pa(const Body& b, const Mat3&) const override {
    const double u = unit_hash(seed_, static_cast<std::uint64_t>(b.id));
    return sigma0_ * std::pow(V0_ / b.shape->local.volume() * std::log(1.0 / (1.0 - u)), 1.0 / m_);
  }

 private:
  double sigma0_, V0_, m_;
  std::uint64_t seed_;
};

}  // namespace

MechanismEntry<StrengthLaw> weibull_strength_law() {
  const double inf = std::numeric_limits<double>::infinity();
  return {"weibull",
          "P_f = 1 - exp(-(V/V0)(sigma/sigma0)^m), one random quantile per rock from its id and strength_seed",
          {{"weibull_sigma0_Pa", 5e6, "Pa", "characteristic strength at the reference volume", 0.0, inf, true, false},
           {"weibull_V0_m3", 1.4e-5, "m^3", "reference volume (a 22/32 mm rock)", 0.0, inf, true, false},
           {"weibull_m", 3.0, "1", "Weibull modulus: the smaller, the wider the scatter", 0.0, 100.0, true, false}},
          [](const ParamValues& p) {
            return std::make_shared<WeibullStrength>(p.at("weibull_sigma0_Pa"), p.at("weibull_V0_m3"), p.at("weibull_m"),
                                                     static_cast<std::uint64_t>(p.at("strength_seed")));
          }};
}

}  // namespace ballast::sim
