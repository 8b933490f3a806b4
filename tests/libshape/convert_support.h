// Shared by the scan-conversion tests: synthetic scans written to a scratch folder, the shared real
// stones folder, and a loose comparison with the ground truth.
#pragma once
#include <filesystem>
#include <string>

#include "ballast/shape/scan/convert_scan.h"
#include "ballast/shape/scan/fidelity.h"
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

inline std::string shared_scans_dir() { return std::string(BALLAST_SHARED_DIR) + "/scans"; }

}  // namespace ballast::test
