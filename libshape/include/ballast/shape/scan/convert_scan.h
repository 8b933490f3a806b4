// One scan file to one convex polyhedron, the whole pipeline: read (read_mesh.h), weld and repair
// (repair_mesh.h) or clean a point cloud (read_point_cloud.h), fix the unit, segment into planar
// regions (segment_planes.h), fit the polyhedron (fit_polyhedron.h), measure it (fidelity.h).
#pragma once
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "ballast/shape/convex_polyhedron.h"
#include "ballast/shape/scan/scan_mesh.h"

namespace ballast::scan {

struct ConvertOptions {
  std::string units = "auto";        // "m", "mm" or "auto" (bounding-box diagonal > 2 -> mm)
  int max_faces = 40;
  std::optional<double> tolerance;   // wanted rms_rel: the coarsest segmentation that reaches it wins
  double min_face_fraction = 0.005;  // faces below this fraction of the surface are dropped
  double angle_deg = 15;             // region-growing normal threshold (the first, coarsest, try)
  bool compare_hull = false;         // also measure the scan's convex hull (hull_rms_rel, hull_hausdorff_rel)
};

struct ConvertResult {
  ConvexPolyhedron polyhedron;  // metres
  TriangleMesh scan;            // metres, welded and repaired (or the cleaned cloud)
  ConvexPolyhedron hull;        // metres
  nlohmann::json record;        // the convert.json record (see docs in convert.cpp of the CLI)
};

// Throws io::IoError (file problems, named) or GeometryError (nothing convex could be fitted).
ConvertResult convert_scan(const std::string& path, const ConvertOptions& options);

}  // namespace ballast::scan
