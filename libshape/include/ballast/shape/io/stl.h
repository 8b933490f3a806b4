// STL, ascii and binary. STL stores loose triangles, so reading welds vertices at identical positions and
// rebuilds the polyhedron as the convex hull of the welded vertices (ConvexPolyhedron::from_points),
// which merges coplanar triangles back into polygon faces; normals and winding in the file are ignored.
//
// Detection: binary if the file size is exactly 84 + 50 n for the triangle count n in its header (even
// if the header starts with "solid", as some exporters write); ascii if it starts with "solid" and
// contains "facet"; a binary header whose count disagrees with the size is an error that says so.
//
// Writing triangulates each (convex) face as a fan. Ascii keeps full precision (bit-exact round trip);
// binary stores float32, so coordinates are rounded to about 7 significant digits: lossy.
#pragma once
#include <array>
#include <string>
#include <vector>

#include "ballast/shape/convex_polyhedron.h"
#include "ballast/shape/io/io_error.h"
#include "ballast/shape/io/polygon_mesh.h"

namespace ballast::io {

enum class StlFormat { Ascii, Binary };

ConvexPolyhedron read_stl(const std::string& path);
// The triangles of an ascii STL (`bytes` is the file, `path` names it in errors), as the file has them;
// scan conversion reads ascii STL scans with it.
using StlTriangle = std::array<Vec3, 3>;
std::vector<StlTriangle> parse_ascii_stl(const std::string& path, std::string bytes,
                                         NonFinite non_finite = NonFinite::Refuse);
void write_stl(const ConvexPolyhedron& shape, const std::string& path, StlFormat format = StlFormat::Binary);

}  // namespace ballast::io
