// Running a scene (`ballast simulate`) to its end condition. The loop lives here; what a run writes
// (probes.csv, VTK frames, checkpoints, summary.json) is done by observers of the command line's
// output layer (tools/output/scene_outputs.h).
#pragma once
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "ballast/sim/scene.h"

namespace ballast::sim {

class SceneObserver {
 public:
  virtual ~SceneObserver() = default;
  // Before the first step (after a restart: before the first step of the continuation).
  virtual void started(const Simulation&) {}
  // After every step.
  virtual void stepped(const Simulation&) {}
  // The run ended: at its end condition, or (`problem` non-empty) stopped by an abnormal state, with
  // the state before the failing step.
  virtual void ended(const Simulation&, const std::string& /*problem*/) {}
};

struct SceneRun {
  std::int64_t steps = 0;  // steps run (not counting those before a restart)
  double wall_s = 0.0;
  std::string problem;     // empty: finished
};

// Runs `world` (the scene's own, or one restored from a checkpoint) with the scene's engine,
// mechanisms and end condition (`steps` >= 0 replaces the end condition by a step count). A fresh
// world whose bodies overlap beyond the scene's limit is refused (InputError). An abnormal state ends
// the run with observers told; then RunError is thrown.
SceneRun run_scene(const Scene& scene, World world, bool restarted, std::int64_t steps, const std::vector<SceneObserver*>& observers);

// The summary of a run's state (summary.json's figures): particles, steps, energy ledger, time steps.
nlohmann::json scene_summary(const Simulation& sim, const SceneRun& run, std::int64_t step0, double dt0);

// Pairs overlapping beyond `max_rel` of the smaller body's volume, as one line naming up to ten;
// empty when none.
std::string initial_overlap_report(Simulation& sim, double max_rel);

// A fingerprint of the scene's physics (materials, pairs, walls, bodies, mechanisms), for checkpoints:
// a checkpoint of another scene is refused on restart.
std::string scene_fingerprint(const Scene& scene);

}  // namespace ballast::sim
