// The engine's standard stages (see engine.h for the order). Each is a separate piece so that a
// scenario can replace or extend one without touching the others.
#pragma once
#include <memory>

#include "ballast/sim/engine.h"

namespace ballast::sim {

// "reset forces": zeroes every body's force and torque.
std::unique_ptr<Stage> make_reset_forces();
// "detect contacts": Verlet-list broad phase on a uniform grid (cell = largest dynamic body + margin;
// walls and other large bodies are tested against the grid's bodies by box). Rebuilds when a body
// may have moved by more than half the margin (translation + circumradius x rotation angle) or when
// bodies changed; contact states are carried over by body id. Also sets the contact law's visiting
// order (World::contact_order): by the Morton code of the grid cell, for cache locality.
std::unique_ptr<Stage> make_broad_phase();
// "contact law": Eliáš's volumetric law on the exact overlap of each candidate pair (parallel).
std::unique_ptr<Stage> make_volumetric_law();
// "sum forces": per body, the sum of its contacts' forces and torques (fixed order) plus gravity.
std::unique_ptr<Stage> make_force_sum();
// "time-step check": critical step from the current contact stiffnesses, every dt_check_every steps.
std::unique_ptr<Stage> make_time_step_check();
// "integrate": leap-frog translation, angular-momentum/quaternion rotation, Cundall damping; driven
// bodies move at their set velocity; placements refreshed. Refuses NaN forces and energy blow-up
// before changing anything, so the state at the error is the last good one.
std::unique_ptr<Stage> make_leapfrog();

}  // namespace ballast::sim
