// A small self-contained HTML page with one interactive 3D view per converted rock: the scan (grey)
// and the fitted polyhedron (coloured faces) side by side, rotating together when dragged, with the
// figures of its convert.json record. Rendering is done by three.js (Debian package libjs-three),
// inlined into the page so that it opens offline; without the package the page has the tables only
// and says why. Scans above ~20k triangles are simplified by vertex clustering for display only.
#pragma once
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "ballast/shape/convex_polyhedron.h"
#include "ballast/shape/scan/scan_mesh.h"

namespace ballast::scan {

struct HtmlRock {
  std::string name;
  TriangleMesh scan;  // metres
  ConvexPolyhedron polyhedron;
  nlohmann::json record;
};

// Vertex-clustering simplification (display only): at most about max_triangles triangles.
TriangleMesh simplify_for_display(const TriangleMesh& mesh, int max_triangles);

void write_scan_html(const std::vector<HtmlRock>& rocks, const std::string& path);

}  // namespace ballast::scan
