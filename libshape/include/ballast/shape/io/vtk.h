// VTK XML output for ParaView: polyhedra as PolyData (.vtp), and series of them as a collection (.pvd).
#pragma once
#include <string>
#include <utility>
#include <vector>

#include "ballast/shape/convex_polyhedron.h"
#include "ballast/shape/io/io_error.h"

namespace ballast::io {

// All polyhedra in one ASCII PolyData file, one polygon cell per face, with the cell arrays body_id
// (Int32: ids[i], or the index i without ids) and volume_m3 (Float64: the body's volume) so that
// ParaView can colour and threshold by body. Full precision. ids, if given, must match in size.
void write_vtp(const std::vector<ConvexPolyhedron>& shapes, const std::string& path, const std::vector<int>* ids = nullptr);

// A ParaView collection: (time, file) per step; files are written as given, so make them relative to
// the directory of the .pvd for the series to move with its files.
void write_pvd(const std::vector<std::pair<double, std::string>>& time_and_files, const std::string& path);

}  // namespace ballast::io
