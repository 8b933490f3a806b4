// The contact model of a run: the normal law, and the optional rolling resistance, with the slots of
// ContactState::law_state each one keeps per contact. The tangential law is Coulomb friction with an
// incremental shear spring (contact law stage) and is not a choice. The World owns its model, so a
// checkpoint restores the same physics.
#pragma once
#include <memory>
#include <string>

#include "ballast/sim/body.h"
#include "ballast/sim/mechanisms/normal_law.h"
#include "ballast/sim/mechanisms/rolling_law.h"

namespace ballast::sim {

struct ContactModel {
  std::shared_ptr<const NormalLaw> normal;    // never null
  std::shared_ptr<const RollingLaw> rolling;  // null: no rolling resistance
  int normal_slot = 0, rolling_slot = 0;      // first slot of each in ContactState::law_state
  // What it was built from (names and every parameter value), for checkpoints and summaries.
  std::string normal_name = "elastic", rolling_name = "none";
  ParamValues params;

  double stiffness_factor() const { return normal->stiffness_factor(); }
  // The default: Eliáš's elastic volumetric law, no rolling resistance.
  static ContactModel elastic();
};

// Rolling radius of a pair: r_a r_b / (r_a + r_b) of their r_eq; walls and driven bodies count as
// infinitely large.
inline double rolling_radius(const Body& a, const Body& b) {
  const double ra = a.dynamic() ? a.shape->local.r_eq() : 0.0, rb = b.dynamic() ? b.shape->local.r_eq() : 0.0;
  if (ra > 0.0 && rb > 0.0) return ra * rb / (ra + rb);
  return ra > 0.0 ? ra : rb;
}

}  // namespace ballast::sim
