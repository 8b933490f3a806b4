// Per-contact state: one record per candidate pair of the broad phase, owned by the pair (never
// shared between contacts, so no contact's update can leak into another's — the defect of Yade's
// volumetric law, which keeps the shear force in the law object).
#pragma once
#include <array>
#include <cstdint>

#include "ballast/shape/types.h"

namespace ballast::sim {

inline constexpr int kContactLawSlots = 4;

struct ContactState {
  Vec3 shear_N = Vec3::Zero();   // shear force on body b, in the tangent plane of `normal`
  Vec3 normal = Vec3::Zero();    // unit, from a to b, of the last step it was real (zero: new contact)
  double normal_force_N = 0.0;   // |F_n| of the last step (for the energy ledger)
  double normal_energy_J = 0.0;  // elastic energy stored by the normal force, integrated over approach
  int separating_plane = -1;     // temporal coherence hint for the overlap kernel
  // The contact model's own per-contact state (mechanisms/contact_model.h assigns the slots: the
  // elasto-plastic normal law keeps its plastic overlap volume, rolling resistance its torque).
  std::array<double, kContactLawSlots> law_state{};
};

struct Contact {
  int a = 0, b = 0;  // body indices, a < b (valid until the bodies change)
  std::int64_t id_a = 0, id_b = 0;  // their ids: contact state follows these across rebuilds
  ContactState state;
  // This step's result (valid when real):
  bool real = false;
  double volume_m3 = 0.0;
  Vec3 point = Vec3::Zero();     // overlap centroid, where the force acts
  Vec3 force_on_b = Vec3::Zero();  // F_n n + F_s; a receives the opposite
  Vec3 torque_on_b = Vec3::Zero();  // a pure torque besides the force's moment (rolling resistance); a gets -it
  bool sliding = false;
};

// The contact's patch, measured on time-step check steps only (for the critical step): the crossing
// loop projected on the contact plane, its area and its second moment about its centroid per unit
// area, S = (1/A) ∫ ρ ρᵀ dA (world frame, m²). Exact for a planar loop that is star-shaped about its
// mean point (convex bodies' crossing loops are).
struct ContactPatch {
  double area_m2 = 0.0;
  Mat3 second_moment_m2 = Mat3::Zero();
};

inline std::uint64_t pair_key(std::int64_t id_a, std::int64_t id_b) {
  if (id_a > id_b) std::swap(id_a, id_b);
  return (static_cast<std::uint64_t>(id_a) << 32) ^ static_cast<std::uint64_t>(id_b);
}

}  // namespace ballast::sim
