// The mechanisms' entries (each defined in its own file next to this one), for catalogue.cpp.
#pragma once
#include "ballast/sim/mechanisms/normal_law.h"
#include "ballast/sim/mechanisms/rolling_law.h"
#include "ballast/sim/mechanisms/strength_law.h"

namespace ballast::sim {

MechanismEntry<NormalLaw> elastic_normal_law();
MechanismEntry<NormalLaw> elastoplastic_normal_law();
MechanismEntry<NormalLaw> viscoelastic_normal_law();
MechanismEntry<RollingLaw> elastic_plastic_rolling_law();
MechanismEntry<StrengthLaw> seed_strength_law();
MechanismEntry<StrengthLaw> weibull_strength_law();
MechanismEntry<StrengthLaw> weibull_scatter_strength_law();
MechanismEntry<StrengthLaw> mohr_coulomb_strength_law();
MechanismEntry<StrengthLaw> size_effect_strength_law();
// f0_Pa_m, shared by the seed's law, the Weibull scatter around it and the size-effect law.
ParamSpec f0_param();

}  // namespace ballast::sim
