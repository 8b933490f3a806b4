// Shared by the scan-conversion tests: synthetic scans written to a scratch folder, the shared real
// stones folder, and a loose comparison with the ground truth.
#pragma once
#include <algorithm>
#include <array>
#include <filesystem>
#include <string>

#include "ballast/shape/scan/convert_scan.h"
#include "ballast/shape/scan/fidelity.h"
#include "ballast/shape/scan/repair_mesh.h"
#include "ballast/shape/scan/segment_planes.h"
#include "ballast/shape/scan/synthetic_scan.h"
#include "test_io_support.h"

namespace ballast::test {

inline scan::SyntheticScan synthetic(uint64_t seed, int faces, scan::ScanForm form = scan::ScanForm::Equant,
                                     int triangles = 20000, double noise = 0.005, int holes = 0) {
  Rng rng(seed);
  scan::SyntheticScanSpec spec;
  spec.faces = faces;
  spec.form = form;
  spec.triangles = triangles;
  spec.noise_rel = noise;
  spec.holes = holes;
  return scan::make_synthetic_scan(rng, spec);
}

inline double volume_error(const scan::ConvertResult& r, const scan::SyntheticScan& s) {
  return std::abs(r.polyhedron.volume() - s.truth.volume()) / s.truth.volume();
}

// Symmetric Hausdorff distance between the fitted polyhedron and the truth, over r_eq of the truth: the
// truth as a triangle mesh (its vertices, then samples of the fit's faces against its triangles).
inline double hausdorff_to_truth(const ConvexPolyhedron& fit, const ConvexPolyhedron& truth) {
  scan::TriangleMesh mesh;
  mesh.vertices = truth.vertices();
  for (int f = 0; f < truth.num_faces(); ++f) {
    const auto face = truth.face(f);
    for (size_t k = 1; k + 1 < face.size(); ++k) mesh.triangles.push_back({face[0], face[k], face[k + 1]});
  }
  const double a = scan::measure_fidelity(mesh, fit, 20000).hausdorff;
  // And the fit's vertices against the truth (exact for convex bodies).
  double b = 0;
  for (const Vec3& v : fit.vertices()) b = std::max(b, scan::distance_to_boundary(truth, v));
  return std::max(a, b) / truth.r_eq();
}

// The exact scan of a polyhedron: each face fan-triangulated, each triangle split into n^2 (a barycentric
// grid), no noise and no triangle across an edge, welded and oriented outward. A grid point is summed
// over its polyhedron vertices in index order, so that an edge's points from its two faces are
// bit-identical and weld.
inline scan::TriangleMesh exact_scan(const ConvexPolyhedron& p, int n) {
  scan::TriangleMesh mesh;
  auto point = [&](int a, int wa, int b, int wb, int c, int wc) {
    std::array<std::pair<int, int>, 3> w = {{{a, wa}, {b, wb}, {c, wc}}};
    std::sort(w.begin(), w.end());
    Vec3 x = Vec3::Zero();
    for (const auto& [v, weight] : w)
      if (weight) x += static_cast<double>(weight) * p.vertices()[v];
    mesh.vertices.push_back(x / static_cast<double>(n));
    return static_cast<int>(mesh.vertices.size()) - 1;
  };
  for (int f = 0; f < p.num_faces(); ++f) {
    const auto loop = p.face(f);
    for (size_t k = 1; k + 1 < loop.size(); ++k) {
      const int A = loop[0], B = loop[k], C = loop[k + 1];
      auto at = [&](int i, int j) { return point(A, n - i, B, i - j, C, j); };
      for (int i = 0; i < n; ++i)
        for (int j = 0; j <= i; ++j) {
          mesh.triangles.push_back({at(i, j), at(i + 1, j), at(i + 1, j + 1)});
          if (j < i) mesh.triangles.push_back({at(i, j), at(i + 1, j + 1), at(i, j + 1)});
        }
    }
  }
  scan::weld_by_position(mesh);
  scan::repair_and_orient(mesh);
  return mesh;
}

// An axis-aligned box of half-extents `half` around `centre`.
inline ConvexPolyhedron box(const Vec3& half, const Vec3& centre = Vec3::Zero()) {
  std::vector<Vec3> corners;
  for (int i = 0; i < 8; ++i)
    corners.push_back(centre +
                      Vec3(i & 1 ? half.x() : -half.x(), i & 2 ? half.y() : -half.y(), i & 4 ? half.z() : -half.z()));
  return ConvexPolyhedron::from_points(corners);
}

// segment_planes with its default parameters for a rock of size r_eq.
inline scan::Segmentation segment(const scan::TriangleMesh& mesh, double r_eq) {
  scan::SegmentParams sp;
  sp.r_eq = r_eq;
  return scan::segment_planes(mesh, sp);
}

}  // namespace ballast::test
