// Weibull-distributed strength (Lim, McDowell and Collop 2004 for ballast; Gladky and Kuna 2017 in
// DEM): P_f = 1 − exp(−(V/V_0)(σ/σ_0)^m). Each rock draws its quantile u in [0, 1) from its id and
// the run's strength seed (so the draw survives restarts and does not depend on the order of checks)
// and breaks when P_f(σ_vM) >= u, i.e. when σ_vM >= σ_0 ((V_0/V) ln(1/(1−u)))^(1/m). Larger rocks are
// weaker on average, by (V_0/V)^(1/m).
//
// "weibull-scatter": the seed's strength f0 / r_eq times a Weibull factor of median 1,
// (ln(1/(1−u)) / ln 2)^(1/m), with the same quantile per rock: the seed's law with its strengths
// scattered, and the seed's law itself as m grows (within 3 % for u in [0.05, 0.95] at m = 100).
// A calibration that frees f0 keeps it: this is the diagnosis's strength-scatter candidate.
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

class WeibullScatterStrength final : public StrengthLaw {
 public:
  WeibullScatterStrength(double f0, double m, std::uint64_t seed) : f0_(f0), m_(m), seed_(seed) {}
  const char* name() const override { return "weibull-scatter"; }
  double strength_Pa(const Body& b, const Mat3&) const override {
    const double u = unit_hash(seed_, static_cast<std::uint64_t>(b.id));
    return f0_ / b.shape->local.r_eq() * std::pow(std::log(1.0 / (1.0 - u)) / std::log(2.0), 1.0 / m_);
  }

 private:
  double f0_, m_;
  std::uint64_t seed_;
};

ParamSpec weibull_m_param() {
  return {"weibull_m", 3.0, "1", "Weibull modulus: the smaller, the wider the scatter", 0.0, 100.0, true, false};
}

}  // namespace

MechanismEntry<StrengthLaw> weibull_scatter_strength_law() {
  return {"weibull-scatter",
          "f_t = f0 / r_eq x (ln(1/(1-u)) / ln 2)^(1/m): the seed's strengths scattered by a Weibull factor of median 1, "
          "one random quantile u per rock from its id and strength_seed",
          {f0_param(), weibull_m_param()},
          [](const ParamValues& p) {
            return std::make_shared<WeibullScatterStrength>(p.at("f0_Pa_m"), p.at("weibull_m"),
                                                            static_cast<std::uint64_t>(p.at("strength_seed")));
          }};
}

MechanismEntry<StrengthLaw> weibull_strength_law() {
  const double inf = std::numeric_limits<double>::infinity();
  return {"weibull",
          "P_f = 1 - exp(-(V/V0)(sigma/sigma0)^m), one random quantile per rock from its id and strength_seed",
          {{"weibull_sigma0_Pa", 5e6, "Pa", "characteristic strength at the reference volume", 0.0, inf, true, false},
           {"weibull_V0_m3", 1.4e-5, "m^3", "reference volume (a 22/32 mm rock)", 0.0, inf, true, false},
           weibull_m_param()},
          [](const ParamValues& p) {
            return std::make_shared<WeibullStrength>(p.at("weibull_sigma0_Pa"), p.at("weibull_V0_m3"), p.at("weibull_m"),
                                                     static_cast<std::uint64_t>(p.at("strength_seed")));
          }};
}

}  // namespace ballast::sim
