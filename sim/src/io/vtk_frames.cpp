#include "ballast/sim/vtk_frames.h"

#include <cstdio>

#include "ballast/shape/io/vtk.h"

namespace ballast::sim {

std::string write_bodies_frame(const World& w, const std::string& vtk_dir, FrameList& frames) {
  std::vector<ConvexPolyhedron> polys;
  std::vector<int> ids;
  for (const Body& b : w.bodies)
    if (!b.facet) {
      polys.push_back(world_polyhedron(b));
      ids.push_back(static_cast<int>(b.id));
    }
  char name[48];
  std::snprintf(name, sizeof name, "bodies_%09lld.vtp", static_cast<long long>(w.step));
  io::write_vtp(polys, vtk_dir + "/" + name, &ids);
  frames.push_back({w.time_s, name});
  return name;
}

}  // namespace ballast::sim
