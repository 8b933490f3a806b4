// How well a convex polyhedron represents a scan: distances between the scan's surface and the
// polyhedron's boundary, both ways. Scan to polyhedron: every scan vertex (area-weighted: a third of
// its triangles' area; points of a cloud weigh one), exact distance to the polyhedron's boundary.
// Polyhedron to scan: a deterministic, area-uniform sampling of the faces, exact distance to the
// nearest scan triangle (or point), found through a uniform grid.
#pragma once
#include "ballast/shape/convex_polyhedron.h"
#include "ballast/shape/scan/scan_mesh.h"

namespace ballast::scan {

struct Fidelity {
  double rms = 0;            // area-weighted rms of scan-to-polyhedron distances (file units)
  double scan_to_poly_max = 0;
  double poly_to_scan_max = 0;
  double hausdorff = 0;      // max of the two maxima
};

// Exact distance from x to the boundary of p (inside or outside).
double distance_to_boundary(const ConvexPolyhedron& p, const Vec3& x);

// poly_samples = 0 skips the polyhedron-to-scan direction (rms and scan_to_poly_max only), which is
// what comparing candidate fits needs, and is slow for a candidate far from the scan.
Fidelity measure_fidelity(const TriangleMesh& scan, const ConvexPolyhedron& poly, int poly_samples = 6000);

}  // namespace ballast::scan
