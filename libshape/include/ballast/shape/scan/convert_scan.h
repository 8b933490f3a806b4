// One scan file to one convex polyhedron, the whole pipeline: read (read_mesh.h), weld and repair
// (repair_mesh.h) or clean a point cloud (read_point_cloud.h), fix the unit, segment into planar
// regions (segment_planes.h), fit candidate polyhedra (fit_polyhedron.h), measure them and the scan's
// convex hull (fidelity.h), keep one.
#pragma once
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "ballast/shape/convex_polyhedron.h"
#include "ballast/shape/scan/scan_mesh.h"

namespace ballast::scan {

// Without tolerance or angle the number of faces is chosen by fidelity: the coarsest fit (region
// growing from 15 degrees down, then, for rough rocks, clustering into more and more planes) whose rms
// distance to the scan is no worse than the scan's convex hull's and at most kDefaultToleranceRel of
// r_eq; a rock whose best fit misses that gets a warning naming both figures. 3 % of r_eq is what 10-30
// faces reach on the rougher half of real stones (docs/convert.md); the hull is the tighter bound on
// smooth or polyhedral ones, and a deeply concave stone cannot get there at all, hence the warning.
constexpr double kDefaultToleranceRel = 0.03;

struct ConvertOptions {
  std::string units = "auto";  // "m", "mm" or "auto" (bounding-box diagonal > 2 -> mm)
  int max_faces = 40;
  std::optional<double> tolerance;   // wanted rms_rel instead of the default target: the coarsest
                                     // segmentation (from angle_deg or 15, times 0.75 per try) that reaches it
  double min_face_fraction = 0.005;  // faces below this fraction of the surface are dropped
  std::optional<double> angle_deg;   // region-growing normal threshold; alone: that one segmentation
};

struct ConvertResult {
  ConvexPolyhedron polyhedron;  // metres
  TriangleMesh scan;            // metres, welded and repaired (or the cleaned cloud)
  ConvexPolyhedron hull;        // metres
  nlohmann::json record;        // the convert.json record (docs/convert.md)
};

// Throws io::IoError (file problems, named) or GeometryError (nothing convex could be fitted).
ConvertResult convert_scan(const std::string& path, const ConvertOptions& options);

}  // namespace ballast::scan
