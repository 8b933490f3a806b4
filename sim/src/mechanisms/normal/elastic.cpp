// Eliáš's volumetric normal law (the seed's): F_n = k_v V, elastic, memoryless.
#include "../entries.h"

namespace ballast::sim {
namespace {

class ElasticNormal final : public NormalLaw {
 public:
  const char* name() const override { return "elastic"; }
  NormalOutput force(const NormalInput& in, double*) const override { return {in.kv_N_m3 * in.volume_m3, 0.0}; }
};

}  // namespace

MechanismEntry<NormalLaw> elastic_normal_law() {
  return {"elastic",
          "F_n = k_v V (Elias 2014, the seed's law): elastic, loading and unloading on the same line",
          {},
          [](const ParamValues&) { return std::make_shared<ElasticNormal>(); }};
}

}  // namespace ballast::sim
