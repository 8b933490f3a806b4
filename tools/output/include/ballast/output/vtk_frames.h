// VTK frames of a run for ParaView: the bodies (wall facets left out) as `<dir>/bodies_<step>.vtp`,
// with a bodies.pvd series written at the end of a loading.
#pragma once
#include <string>
#include <utility>
#include <vector>

#include "ballast/sim/scenarios/observer.h"
#include "ballast/sim/world.h"

namespace ballast::output {

using FrameList = std::vector<std::pair<double, std::string>>;

// Writes the frame and appends it to `frames`; returns the file name (relative to vtk_dir).
std::string write_bodies_frame(const sim::World& w, const std::string& vtk_dir, FrameList& frames);

// Writes frames of a loading into a folder: at its start, when the plate reverses, at its end, and
// either every `every` steps or (every = 0) at each break; the .pvd series at the end.
class VtkFrames final : public sim::RunObserver {
 public:
  VtkFrames(std::string dir, int every) : dir_(std::move(dir)), every_(every) {}
  void moment(const sim::Simulation& sim, const std::string& what) override;
  void broke(const sim::Simulation& sim, const sim::BreakRecord&) override;
  void step(const sim::Simulation& sim) override;
  // Where the frames of the next loading go (a series of loadings, one folder each).
  void set_dir(std::string dir) { dir_ = std::move(dir); }

 private:
  void frame(const sim::World& w);
  std::string dir_;
  int every_;
  FrameList frames_;
  std::int64_t last_step_ = -1;
  std::int64_t last_break_step_ = -1;
};

}  // namespace ballast::output
