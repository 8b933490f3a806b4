// Yade's textPolyhedra format (yade.export.textPolyhedra / yade.ymport.textPolyhedra), for packs.
//
// Lines starting with '#' are comments. Per polyhedron: "id nvertices nfaces", then nvertices lines
// "x y z" in world coordinates (metres), then nfaces lines of 0-based vertex indices, one face each.
// Yade's face winding is not reliable, so reading rebuilds each body as the convex hull of its vertices
// (the hull may have fewer faces than the file: coplanar triangles are merged); the face lines are only
// checked to be in-range indices, which catches misaligned or truncated files.
#pragma once
#include <string>
#include <vector>

#include "ballast/shape/convex_polyhedron.h"
#include "ballast/shape/io/io_error.h"

namespace ballast::io {

struct YadeBody {
  int id = 0;
  ConvexPolyhedron shape;  // world coordinates
};

std::vector<YadeBody> read_yade_text(const std::string& path);
// Full precision; readable by Yade's ymport.textPolyhedra (which is why there are no blank lines).
void write_yade_text(const std::vector<YadeBody>& bodies, const std::string& path);

}  // namespace ballast::io
