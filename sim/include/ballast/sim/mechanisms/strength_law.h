// The strength of a rock: the von Mises stress of its particle stress at which it breaks into four
// (crushing.h). One law per run; each is one file in sim/src/mechanisms/strength/, registered in
// sim/src/mechanisms/catalogue.cpp, chosen by the config key `crush_criterion`.
#pragma once
#include "ballast/sim/body.h"
#include "ballast/sim/mechanisms/mechanism.h"

namespace ballast::sim {

class StrengthLaw {
 public:
  virtual ~StrengthLaw() = default;
  virtual const char* name() const = 0;
  // Von Mises stress (Pa) at which `rock` breaks under the stress state `sigma` (tension positive);
  // +infinity when this stress state can never break it.
  virtual double strength_Pa(const Body& rock, const Mat3& sigma) const = 0;
};

}  // namespace ballast::sim
