// Object File Format (Geomview OFF): the simplest lossless exchange of one convex polyhedron.
//
// Read: optional "OFF" header (its counts may follow on the same line), "nvertices nfaces [nedges]",
// the vertices "x y z", the faces "n i0 ... i(n-1)" (0-based; trailing per-face colours are ignored).
// '#' starts a comment; blank lines are skipped. The result is validated by ConvexPolyhedron::from_mesh.
// The header words COFF, NOFF and CNOFF are read too (what follows x y z on a vertex line is ignored).
// The counts are checked against the bytes that follow them before anything is allocated.
// Write: shortest round-trip decimals, so write + read gives bit-identical vertices.
#pragma once
#include <string>

#include "ballast/shape/convex_polyhedron.h"
#include "ballast/shape/io/io_error.h"
#include "ballast/shape/io/polygon_mesh.h"

namespace ballast::io {

// The mesh as the file has it (counts and indices checked). Scan conversion reads OFF scans (not
// convex) through this, so that `info` and `convert` refuse the same files.
PolygonMesh read_off_mesh(const std::string& path, NonFinite non_finite = NonFinite::Refuse);

ConvexPolyhedron read_off(const std::string& path);
void write_off(const ConvexPolyhedron& shape, const std::string& path);

}  // namespace ballast::io
