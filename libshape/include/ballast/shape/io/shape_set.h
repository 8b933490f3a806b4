// The project's native, versioned shape-set format (".shapes.json"), and dispatch to every format by
// file extension. The layout and the versioning rules are documented in docs/formats.md:
//
//   {"format": "ballast-shapes", "version": 1, "units": "m" | "mm",
//    "provenance": {free object: tool, tool_version, created_utc, sources, generator settings, seed...},
//    "shapes": [{"name": "...", "vertices": [[x, y, z], ...], "faces": [[i, j, k, ...], ...],
//                "attributes": {free object}}, ...]}
//
// Faces are 0-based, counter-clockwise seen from outside; every shape is validated by
// ConvexPolyhedron::from_mesh. In memory a ShapeSet is always in metres.
#pragma once
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "ballast/shape/convex_polyhedron.h"
#include "ballast/shape/io/io_error.h"

namespace ballast::io {

inline constexpr const char* kShapeSetFormat = "ballast-shapes";
inline constexpr int kShapeSetVersion = 1;  // the newest version this build reads and the one it writes

struct ShapeEntry {
  std::string name;
  ConvexPolyhedron shape;
  nlohmann::json attributes = nlohmann::json::object();
};

struct ShapeSet {
  nlohmann::json provenance = nlohmann::json::object();
  std::vector<ShapeEntry> shapes;
};

// {"tool": "ballast", "tool_version": BALLAST_VERSION, "created_utc": now in ISO 8601}.
nlohmann::json make_provenance();

// Errors name the file and, for a bad shape, its index and name:
// "set.shapes.json: shape 12 ('rock_0012'): <what>". Units "mm" are converted to metres.
ShapeSet read_shape_set(const std::string& path);
// Full precision in metres (bit-exact round trip); "mm" multiplies by 1000 on the way out, which is
// not bit-exact. Keys tool, tool_version and created_utc missing from the provenance are filled in.
void write_shape_set(const ShapeSet& set, const std::string& path, const std::string& units = "m");

// By extension: .shapes.json (native), .off, .obj, .stl, .txt (Yade textPolyhedra). A file of another
// format becomes a set with provenance {"source": path, "source_format": ...} and shapes named after
// the file (.off/.obj/.stl) or "yade_<id>" (.txt), with attributes source_file (and yade_id).
ShapeSet read_shapes_any(const std::string& path);
// The same extensions; .off, .obj and .stl (binary) hold exactly one shape, and a set of any other
// size is an error. .txt takes the Yade ids from the attribute yade_id where present, else the index.
void write_shapes_any(const ShapeSet& set, const std::string& path);

}  // namespace ballast::io
