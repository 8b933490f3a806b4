#include "ballast/output/vtk_frames.h"

#include <cstdio>
#include <filesystem>

#include "ballast/shape/io/vtk.h"

namespace ballast::output {

std::string write_bodies_frame(const sim::World& w, const std::string& vtk_dir, FrameList& frames) {
  std::vector<ConvexPolyhedron> polys;
  std::vector<int> ids;
  for (const sim::Body& b : w.bodies)
    if (!b.facet) {
      polys.push_back(sim::world_polyhedron(b));
      ids.push_back(static_cast<int>(b.id));
    }
  char name[48];
  std::snprintf(name, sizeof name, "bodies_%09lld.vtp", static_cast<long long>(w.step));
  io::write_vtp(polys, vtk_dir + "/" + name, &ids);
  frames.push_back({w.time_s, name});
  return name;
}

void VtkFrames::frame(const sim::World& w) {
  std::filesystem::create_directories(dir_);
  write_bodies_frame(w, dir_, frames_);
  last_step_ = w.step;
}

void VtkFrames::moment(const sim::Simulation& sim, const std::string& what) {
  if (what == "start") frames_.clear();
  frame(sim.world());
  if (what == "end" && !frames_.empty()) io::write_pvd(frames_, dir_ + "/bodies.pvd");
}

void VtkFrames::broke(const sim::Simulation& sim, const sim::BreakRecord&) {
  // One frame per step with breaks (several rocks may break in one step).
  if (every_ == 0 && sim.world().step != last_break_step_) {
    last_break_step_ = sim.world().step;
    frame(sim.world());
  }
}

void VtkFrames::step(const sim::Simulation& sim) {
  if (every_ > 0 && sim.world().step % every_ == 0) frame(sim.world());
}

}  // namespace ballast::output
