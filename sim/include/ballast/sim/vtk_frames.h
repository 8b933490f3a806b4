// VTK frames of a run for ParaView: the bodies (wall facets left out) of the current step as
// `<vtk_dir>/bodies_<step>.vtp`, recorded as (time, file name) for a .pvd series.
#pragma once
#include <string>
#include <utility>
#include <vector>

#include "ballast/sim/world.h"

namespace ballast::sim {

using FrameList = std::vector<std::pair<double, std::string>>;

// Writes the frame and appends it to `frames`; returns the file name (relative to vtk_dir).
std::string write_bodies_frame(const World& w, const std::string& vtk_dir, FrameList& frames);

}  // namespace ballast::sim
