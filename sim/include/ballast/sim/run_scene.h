// Running a scene to its end condition with the outputs of `ballast simulate` (docs/scene.md):
//   summary.json   settings used (with defaults), particles, steps, wall_s, steps_per_s, mean real
//                  contacts, energy ledger and balance, time-step notices, conventions
//   probes.csv     every probe_every steps: kinetic energy, contacts, forces on walls and driven bodies
//   vtk/           bodies_<step>.vtp + contacts_<step>.vtp, with bodies.pvd / contacts.pvd series
//   checkpoint.bin the final state (and every checkpoint_every steps); before an abnormal stop too
#pragma once
#include <nlohmann/json.hpp>
#include <string>

#include "ballast/sim/scene.h"

namespace ballast::sim {

struct RunOptions {
  std::string out_dir;
  std::string restart;        // checkpoint to continue from ("" : start from the scene)
  int threads = 0;            // > 0 overrides the scene
  std::int64_t steps = -1;    // >= 0 overrides the scene's end condition with a step count
  bool progress = true;       // a progress line on stderr, only when it is a terminal
};

// Returns the summary (also written). On an abnormal stop writes checkpoint.bin, the probes so far and
// summary.json with "status": "stopped", then throws SimError with the reason.
nlohmann::json run_scene(Scene scene, const RunOptions& options);

// Pairs overlapping beyond `max_rel` of the smaller body's volume, as one line naming up to ten;
// empty when none.
std::string initial_overlap_report(Simulation& sim, double max_rel);

}  // namespace ballast::sim
