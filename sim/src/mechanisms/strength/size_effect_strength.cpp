// A strength size effect with a free exponent: f_t = (f_0 / r_ref) (r_ref / r_eq)^α. At α = 1 this is
// the seed's f_0 / r_eq; α = 0 makes strength independent of size; the reference radius keeps f_0 in
// Pa·m and the strength of an r_ref rock at f_0 / r_ref for any α, so f_0 and α can be fitted apart.
#include <cmath>

#include "../entries.h"

namespace ballast::sim {
namespace {

class SizeEffectStrength final : public StrengthLaw {
 public:
  SizeEffectStrength(double f0, double alpha, double r_ref) : f0_(f0), alpha_(alpha), r_ref_(r_ref) {}
  const char* name() const override { return "size-effect"; }
  double strength_Pa(const Body& b, const Mat3&) const override {
    return f0_ / r_ref_ * std::pow(r_ref_ / b.shape->local.r_eq(), alpha_);
  }

 private:
  double f0_, alpha_, r_ref_;
};

}  // namespace

MechanismEntry<StrengthLaw> size_effect_strength_law() {
  return {"size-effect", "f_t = (f0 / r_ref) (r_ref / r_eq)^alpha: the seed's law at alpha = 1",
          {f0_param(),
           {"size_effect_alpha", 1.0, "1", "exponent of the size effect (1: the seed's law, 0: none)", 0.0, 4.0, false, false},
           {"size_effect_r_ref_m", 0.015, "m", "reference radius (r_eq of a 22/32 mm rock)", 0.0,
            std::numeric_limits<double>::infinity(), true, false}},
          [](const ParamValues& p) {
            return std::make_shared<SizeEffectStrength>(p.at("f0_Pa_m"), p.at("size_effect_alpha"), p.at("size_effect_r_ref_m"));
          }};
}

}  // namespace ballast::sim
