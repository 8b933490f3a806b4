// How well a convex polyhedron represents a scan: distances between the scan's surface and the
// polyhedron's boundary, both ways. Scan to polyhedron: every scan vertex (area-weighted: a third of
// its triangles' area; points of a cloud weigh one), exact distance to the polyhedron's boundary.
// Polyhedron to scan: a deterministic, area-uniform sampling of the faces, exact distance to the
// nearest scan triangle (or point), found through a uniform grid.
#pragma once
#include <array>
#include <vector>

#include "ballast/shape/convex_polyhedron.h"
#include "ballast/shape/scan/scan_mesh.h"

namespace ballast::scan {

struct Fidelity {
  double rms = 0;  // area-weighted rms of scan-to-polyhedron distances (file units)
  double scan_to_poly_max = 0;
  double poly_to_scan_max = 0;
  double hausdorff = 0;  // max of the two maxima
};

// Exact distance from x to the boundary of p (inside or outside).
double distance_to_boundary(const ConvexPolyhedron& p, const Vec3& x);

// A scan prepared for measuring several polyhedra against it: the vertices' weights, and its triangles
// (or points) binned by their bounding boxes in a uniform grid, about four per occupied cell, for
// nearest-distance queries that search shells of cells outward until no closer element can exist.
// Keeps a reference to the scan.
class ScanSurface {
 public:
  explicit ScanSurface(const TriangleMesh& scan);
  const TriangleMesh& scan() const { return scan_; }
  const std::vector<double>& vertex_weights() const { return weight_; }  // a third of the triangles' area, or 1
  // Exact distance from x to the scan's surface (nearest triangle or point).
  double distance(const Vec3& x) const;
  // The same if it exceeds `floor`; otherwise some value <= floor (the search stops at the first element
  // within floor), which is all a running maximum needs.
  double distance_beyond(const Vec3& x, double floor) const;

 private:
  std::array<int, 3> coords(const Vec3& p) const;
  size_t index(int x, int y, int z) const { return (static_cast<size_t>(z) * dims_[1] + y) * dims_[0] + x; }
  double distance2(const Vec3& p, int e) const;

  const TriangleMesh& scan_;
  std::vector<double> weight_;
  Vec3 origin_ = Vec3::Zero();
  double cell_ = 1;
  int dims_[3] = {1, 1, 1};
  std::vector<int> start_, items_;
};

// poly_samples = 0 skips the polyhedron-to-scan direction (rms and scan_to_poly_max only), which is
// what comparing candidate fits needs. The second form reuses a prepared scan.
Fidelity measure_fidelity(const TriangleMesh& scan, const ConvexPolyhedron& poly, int poly_samples = 6000);
Fidelity measure_fidelity(const ScanSurface& surface, const ConvexPolyhedron& poly, int poly_samples = 6000);

}  // namespace ballast::scan
