// Object File Format (Geomview OFF): the simplest lossless exchange of one convex polyhedron.
//
// Read: optional "OFF" header (its counts may follow on the same line), "nvertices nfaces [nedges]",
// the vertices "x y z", the faces "n i0 ... i(n-1)" (0-based; trailing per-face colours are ignored).
// '#' starts a comment; blank lines are skipped. The result is validated by ConvexPolyhedron::from_mesh.
// Write: shortest round-trip decimals, so write + read gives bit-identical vertices.
#pragma once
#include <string>

#include "ballast/shape/convex_polyhedron.h"
#include "ballast/shape/io/io_error.h"

namespace ballast::io {

ConvexPolyhedron read_off(const std::string& path);
void write_off(const ConvexPolyhedron& shape, const std::string& path);

}  // namespace ballast::io
