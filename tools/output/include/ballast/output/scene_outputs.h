// What `ballast simulate` writes while a scene runs (docs/scene.md), as an observer of sim::run_scene:
//   summary.json   settings used (with defaults), particles, steps, wall_s, steps_per_s, mean real
//                  contacts, energy ledger and balance, time-step notices, conventions
//   probes.csv     every probe_every steps: kinetic energy, contacts, forces on walls and driven bodies;
//                  a restart into the same folder keeps the rows up to the checkpoint's step and goes on
//   vtk/           bodies_<step>.vtp + contacts_<step>.vtp, with bodies.pvd / contacts.pvd series
//   checkpoint.bin the final state (and every checkpoint_every steps); before an abnormal stop too
#pragma once
#include <chrono>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "ballast/sim/run/run_scene.h"

namespace ballast::output {

class SceneOutputs final : public sim::SceneObserver {
 public:
  SceneOutputs(const sim::Scene& scene, std::string dir, std::string restart_from, bool progress);
  void started(const sim::Simulation& sim) override;
  void stepped(const sim::Simulation& sim) override;
  void ended(const sim::Simulation& sim, const std::string& problem) override;
  const nlohmann::json& summary() const { return summary_; }

 private:
  void probe(const sim::Simulation& sim);
  void frame(const sim::World& w);
  void fill(const sim::Simulation& sim, const std::string& problem, bool running);
  void flush(const sim::World& w, bool checkpoint);

  const sim::Scene& scene_;
  std::string dir_, restart_, fingerprint_;
  bool progress_;
  std::string header_, rows_;
  std::vector<std::int64_t> driven_;
  std::vector<std::pair<double, std::string>> body_frames_, contact_frames_;
  std::int64_t last_frame_ = -1, step0_ = 0, last_probe_ = -1;
  double dt0_ = 0.0;
  bool walls_written_ = false;
  long long contacts_sum_ = 0, samples_ = 0;
  std::chrono::steady_clock::time_point t0_, last_print_;
  nlohmann::json summary_;
};

}  // namespace ballast::output
