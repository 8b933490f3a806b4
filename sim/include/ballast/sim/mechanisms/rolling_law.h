// Rolling resistance: a torque at a contact that opposes the relative rolling of the two bodies, on top
// of the force's own moment. Off by default (polyhedra resist rolling by their shape); offered as a
// model term because calibrations of simplified shapes use it. One file per law in
// sim/src/mechanisms/rolling/, registered in sim/src/mechanisms/catalogue.cpp.
#pragma once
#include "ballast/shape/types.h"
#include "ballast/sim/mechanisms/mechanism.h"

namespace ballast::sim {

struct RollingInput {
  Vec3 normal = Vec3::Zero();         // unit, a to b, this step
  Vec3 previous_normal = Vec3::Zero();  // of the last step (zero for a new contact)
  Vec3 rotation_rad = Vec3::Zero();   // relative rotation of b with respect to a during the last step
  double normal_force_N = 0.0;
  double radius_m = 0.0;              // effective rolling radius of the pair, r_a r_b / (r_a + r_b) (r_eq)
  double ks_N_m = 0.0;                // the pair's shear stiffness
};

struct RollingOutput {
  Vec3 torque_on_b_Nm = Vec3::Zero();
  double dissipated_J = 0.0;
  double stored_J = 0.0;
};

class RollingLaw {
 public:
  virtual ~RollingLaw() = default;
  virtual const char* name() const = 0;
  virtual int state_slots() const = 0;
  virtual RollingOutput torque(const RollingInput& in, double* state) const = 0;
  // Rotational stiffness (N m / rad) about any tangent axis, for the time-step check.
  virtual double stiffness_Nm(double radius_m, double ks_N_m) const = 0;
  // Energy stored in a contact's state (J), for the ledger.
  virtual double stored_J(const double* state, double radius_m, double ks_N_m) const = 0;
};

}  // namespace ballast::sim
