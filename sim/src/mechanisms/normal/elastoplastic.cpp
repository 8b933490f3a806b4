// An elasto-plastic volumetric normal law (Walton–Braun's linear hysteresis written for overlap
// volumes): a contact loads along F = k_v V and unloads or reloads along the stiffer line
// F = k_u (V − V_p), k_u = ratio × k_v, where V_p is the plastic overlap volume left by the largest
// load so far. Real ballast unloads several times stiffer than it loads; an elastic law recovers too much.
//
//   virgin branch   k_u (V − V_p) >= k_v V:  F = k_v V, and V_p = V (1 − k_v / k_u)
//   elastic branch  otherwise:               F = max(0, k_u (V − V_p))
//
// Energy: on the elastic branch all normal work is stored. On the virgin branch the stored energy of
// the unloading line is F² / (2 k_u A) = (k_v / k_u) of the work k_v V dδ done (exactly for a contact
// whose area A does not change), so the fraction 1 − k_v / k_u of each virgin increment is dissipated;
// a load–unload cycle thus dissipates its loop area. Per-contact state: V_p (one slot).
#include "../entries.h"

#include <algorithm>

namespace ballast::sim {
namespace {

class ElastoPlasticNormal final : public NormalLaw {
 public:
  explicit ElastoPlasticNormal(double ratio) : ratio_(ratio) {}
  const char* name() const override { return "elastoplastic"; }
  int state_slots() const override { return 1; }
  NormalOutput force(const NormalInput& in, double* state) const override {
    double& plastic = state[0];
    const double virgin = in.kv_N_m3 * in.volume_m3;
    const double elastic = ratio_ * in.kv_N_m3 * (in.volume_m3 - plastic);
    if (elastic >= virgin) {
      plastic = in.volume_m3 * (1.0 - 1.0 / ratio_);
      return {virgin, 1.0 - 1.0 / ratio_};
    }
    return {std::max(0.0, elastic), 0.0};
  }
  double stiffness_factor() const override { return ratio_; }
  double stored_fraction_when_fresh() const override { return 1.0 / ratio_; }
  bool plastic() const override { return true; }

 private:
  double ratio_;
};

}  // namespace

MechanismEntry<NormalLaw> elastoplastic_normal_law() {
  return {"elastoplastic",
          "loads along F = k_v V, unloads and reloads along F = k_u (V - V_p), k_u = ratio k_v, V_p the plastic overlap",
          {{"unloading_stiffness_ratio", 5.0, "1", "k_u / k_v: unloading stiffness over loading stiffness", 1.0,
            1e3, false, false}},
          [](const ParamValues& p) { return std::make_shared<ElastoPlasticNormal>(p.at("unloading_stiffness_ratio")); }};
}

}  // namespace ballast::sim
