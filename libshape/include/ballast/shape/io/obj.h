// Wavefront OBJ, one convex polyhedron per file (all faces of the file form one mesh).
//
// Read: "v x y z" (an optional w, or r g b vertex colours, are ignored) and "f a b c ..." where each
// reference is i, i/t, i/t/n or i//n, 1-based or negative (relative to the vertices so far). Texture,
// normal, grouping, smoothing and material statements (vt vn vp g o s usemtl mtllib) and line/point
// elements (l p) are ignored; anything else is an error. Validated by ConvexPolyhedron::from_mesh.
// Write: "v" and "f" lines only, shortest round-trip decimals (bit-exact round trip).
#pragma once
#include <string>

#include "ballast/shape/convex_polyhedron.h"
#include "ballast/shape/io/io_error.h"
#include "ballast/shape/io/polygon_mesh.h"

namespace ballast::io {

// The mesh as the file has it (references checked in range); scan conversion reads OBJ scans with it.
PolygonMesh read_obj_mesh(const std::string& path, NonFinite non_finite = NonFinite::Refuse);
ConvexPolyhedron read_obj(const std::string& path);
void write_obj(const ConvexPolyhedron& shape, const std::string& path);

}  // namespace ballast::io
