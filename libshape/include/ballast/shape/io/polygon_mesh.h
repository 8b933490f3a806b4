// A polygon mesh as a file has it: vertices and faces (vertex indices, checked in range), nothing
// about its shape. The OFF and OBJ readers return one; the shape readers then validate it as a convex
// polyhedron, scan conversion reads it as a scan (not convex, possibly with NaN points).
#pragma once
#include <vector>

#include "ballast/shape/types.h"

namespace ballast::io {

struct PolygonMesh {
  std::vector<Vec3> vertices;
  std::vector<std::vector<int>> faces;
};

// What the mesh readers accept as coordinates: always within +-kMaxCoordinate (input_file.h); NaN and
// infinities only where the caller drops them itself (scans, whose scanners write NaN for lost points).
enum class NonFinite { Refuse, Accept };

}  // namespace ballast::io
