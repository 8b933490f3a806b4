// The seed's size-dependent strength (its eq. 2, after Lobo-Guerrero and Vallejo): f_t = f_0 / r_eq.
#include "../entries.h"

namespace ballast::sim {
namespace {

class SeedStrength final : public StrengthLaw {
 public:
  explicit SeedStrength(double f0) : f0_(f0) {}
  const char* name() const override { return "seed"; }
  double strength_Pa(const Body& rock, const Mat3&) const override { return f0_ / rock.shape->local.r_eq(); }

 private:
  double f0_;
};

}  // namespace

ParamSpec f0_param() {
  return {"f0_Pa_m", 7.5e4, "Pa m",
          "strength constant: f_t = f0 / r_eq with r_eq in m (Yade's strength in Pa mm = 1000 f0)", 0.0,
          std::numeric_limits<double>::infinity(), true, false};
}

MechanismEntry<StrengthLaw> seed_strength_law() {
  return {"seed", "f_t = f0 / r_eq (the seed's eq. 2): smaller rocks are stronger", {f0_param()},
          [](const ParamValues& p) { return std::make_shared<SeedStrength>(p.at("f0_Pa_m")); }};
}

}  // namespace ballast::sim
