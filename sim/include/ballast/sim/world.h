// The state of a simulation: materials, bodies (with their placed geometry), contacts, clock and
// energy ledger. Stages of the step pipeline (engine.h) read and change it; a checkpoint saves it.
#pragma once
#include <cstdint>
#include <functional>
#include <limits>
#include <vector>

#include "ballast/sim/body.h"
#include "ballast/sim/contact.h"
#include "ballast/sim/material.h"
#include "ballast/sim/mechanisms/contact_model.h"

namespace ballast::sim {

// Running energy account (J). Stored energies are values now; the others accumulate from the start.
// Balance: kinetic + potential + normal + shear + rolling + damped + friction + plastic + removed
// - work_driven - placed stays constant up to the integration error; `residual()` is the drift
// relative to the largest term.
struct EnergyLedger {
  double kinetic_J = 0.0;         // translational + rotational, dynamic bodies
  double potential_J = 0.0;       // gravity, -m g·x summed (reference: the origin)
  double normal_elastic_J = 0.0;  // stored by normal forces in current contacts
  double shear_elastic_J = 0.0;   // |F_s|^2 / (2 k_s) over current contacts
  double damping_J = 0.0;         // dissipated by Cundall damping, cumulative
  double friction_J = 0.0;        // dissipated by Coulomb sliding, cumulative
  double driven_work_J = 0.0;     // done on the bodies by driven bodies, cumulative
  double removed_J = 0.0;         // energy of bodies removed or contacts dropped (crushing), cumulative
  double plastic_J = 0.0;         // dissipated by a plastic or viscous normal law, cumulative
  double rolling_elastic_J = 0.0; // stored by rolling resistance in current contacts
  // Energy given to contacts found already overlapping (placed or broken into each other, or a first
  // step's penetration: k_v V² / 2A), cumulative: it enters the balance like work put in, so that a
  // pack placed with overlaps does not count as energy created.
  double placed_J = 0.0;
  // Kinetic energy removed when a body's inertia was scaled up with its momentum kept
  // (EngineSettings::inertia_floor), cumulative: it leaves like dissipation.
  double inertia_scaling_J = 0.0;
  double initial_total_J = 0.0;   // total at step 0
  double potential_max_J = -std::numeric_limits<double>::infinity();  // highest potential seen (bodies added later raise it)
  double total() const {
    return kinetic_J + potential_J + normal_elastic_J + shear_elastic_J + damping_J + friction_J - driven_work_J + removed_J +
           plastic_J + rolling_elastic_J - placed_J + inertia_scaling_J;
  }
  double residual() const;
};

class World {
 public:
  MaterialTable materials;
  // The contact model (normal law, rolling resistance) every contact of this world uses.
  ContactModel contact_model = ContactModel::elastic();
  std::vector<Body> bodies;
  std::vector<Placement> placements;  // parallel to bodies
  std::vector<Contact> contacts;      // candidate pairs, sorted by (a, b)
  // Per body, its contacts in ascending contact order: contact_refs[contact_start[i] .. [i+1]) holds
  // 2 k + (1 if the body is contact k's b). Rebuilt with the contact list.
  std::vector<int> contact_start, contact_refs;
  // The order in which the contact law visits the contacts (by grid cell, for cache locality; no
  // result depends on it). Rebuilt with the contact list.
  std::vector<int> contact_order;
  // Per contact (same index), written by the contact law on time-step check steps only.
  std::vector<ContactPatch> contact_patches;
  double time_s = 0.0;
  std::int64_t step = 0;
  double dt_s = 0.0;
  // Laboratory seconds per simulated second: the clock of rate-dependent laws (a viscous normal law).
  // A load test sets it each step to the crosshead speed over the laboratory's (the press is simulated
  // faster than it runs); 1 elsewhere.
  double lab_time_per_s = 1.0;
  // The step below which no body may pull it (EngineSettings::inertia_floor; 0: none), set when the
  // run starts: a body whose critical step is shorter gets its inertia scaled instead.
  double dt_floor_s = 0.0;
  // The next step checks the critical time step whatever the step count (set after a break: small
  // fragments in deep contacts are much stiffer for their mass than their parent).
  bool time_step_check_pending = false;
  EnergyLedger energy;
  // Bumped whenever bodies are added, removed or replaced: the broad phase rebuilds, and every
  // contact keyed on a body that no longer exists is dropped.
  std::uint64_t topology_version = 0;
  std::int64_t next_id = 0;

  // Adds a body (id assigned when b.id < 0 or already taken ... ids are always assigned here).
  int add(Body b);
  // Replaces body i by `b` (new id), e.g. a parent by its first fragment.
  void replace(int i, Body b);
  // Removes the bodies for which `drop` is true; returns how many. Their contacts are dropped.
  int remove_if(const std::function<bool(const Body&)>& drop);
  // Raises body i's inertia by `factor` (> 1) with its linear and angular momentum kept; the kinetic
  // energy this removes goes to energy.inertia_scaling_J (EngineSettings::inertia_floor).
  void scale_inertia(int i, double factor);
  // Raises body i's inertia so that its critical step, `critical_s` now, becomes `target_s` (> critical_s):
  // the critical step grows with the square root of the inertia, so the factor is (target / critical)^2,
  // with a margin of 1e-12 that keeps round-off from leaving it just under the target.
  void raise_critical_step(int i, double critical_s, double target_s);
  int dynamic_count() const;
  double dynamic_mass_kg() const;
  // Smallest r_eq over dynamic bodies (m); 0 if none.
  double min_dynamic_r_eq() const;
};

}  // namespace ballast::sim
