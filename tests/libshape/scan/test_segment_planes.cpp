// segment_planes and PlaneMoments on cases with known answers: a checkerboard of points off a plane
// (the plane and the rms back exactly) and the exact scan of a box (its six faces, its area).
#include <catch2/catch.hpp>

#include "ballast/shape/scan/segment_planes.h"
#include "convert_support.h"

using namespace ballast;

namespace {

const Vec3 kBoxHalf(0.03, 0.02, 0.015);
const Vec3 kBoxCentre(0.1, -0.2, 0.05);

// The box face whose outward normal is closest to n.
int nearest_face(const ConvexPolyhedron& p, const Vec3& n) {
  int best = 0;
  for (int f = 1; f < p.num_faces(); ++f)
    if (p.planes()[f].n.dot(n) > p.planes()[best].n.dot(n)) best = f;
  return best;
}

}  // namespace

TEST_CASE("PlaneMoments::fit: a plane and the rms of points off it", "[convert][scan]") {
  // 10 x 10 points on the plane n.x = d, alternately h above and below it: the in-plane coordinates do
  // not correlate with the offsets (each row sums the signs to zero), so the covariance's smallest
  // eigenvalue is h^2 with eigenvector n.
  const Vec3 n = Vec3(1, 2, 2) / 3.0;
  const double d = 0.05, h = 1e-4;
  const Vec3 u = n.cross(Vec3::UnitX()).normalized(), v = n.cross(u);
  scan::PlaneMoments m;
  for (int i = 0; i < 10; ++i)
    for (int j = 0; j < 10; ++j) {
      const Vec3 x = d * n + 0.002 * (i - 4.5) * u + 0.003 * (j - 4.5) * v + ((i + j) % 2 ? h : -h) * n;
      scan::PlaneMoments s;
      s.weight = 1;
      s.sum = x;
      s.second = x * x.transpose();
      s.normal_sum = n;
      m.add(s);
    }
  double rms = 0;
  const Plane p = m.fit(&rms);
  CHECK((p.n - n).norm() < 1e-9);
  CHECK(std::abs(p.d - d) < 1e-12);
  CHECK(std::abs(rms - h) < 1e-9 * h + 1e-12);
  // The orientation follows the summed normals.
  m.normal_sum = -m.normal_sum;
  const Plane q = m.fit();
  CHECK((q.n + n).norm() < 1e-9);
  CHECK(std::abs(q.d + d) < 1e-12);
}

TEST_CASE("segment_planes: the exact scan of a box gives its six faces", "[convert][scan]") {
  const ConvexPolyhedron box = test::box(kBoxHalf, kBoxCentre);
  const scan::TriangleMesh mesh = test::exact_scan(box, 20);
  const scan::Segmentation seg = test::segment(mesh, box.r_eq());
  REQUIRE(seg.regions.size() == 6);
  std::vector<int> matched(6, 0);
  for (const auto& region : seg.regions) {
    const int f = nearest_face(box, region.plane.n);
    ++matched[f];
    CHECK((region.plane.n - box.planes()[f].n).norm() < 1e-9);
    CHECK(std::abs(region.plane.d - box.planes()[f].d) < 1e-9 * box.r_eq());
    // The rms comes from raw second moments (E[x x^T] - m m^T at coordinates of 0.2 m): rounding leaves
    // a variance of ~1e-18 m^2, an rms of ~1e-9 m.
    CHECK(region.rms < 1e-6 * box.r_eq());
    // A region holds cells of its face only: at most the face's area.
    CHECK(region.moments.weight <= box.face_area(f) * (1 + 1e-9));
    for (int c : region.cells)
      CHECK(seg.cell_normal[c].dot(region.plane.n) >= std::cos(scan::SegmentParams{}.angle_deg * M_PI / 180) - 1e-12);
  }
  for (int f = 0; f < 6; ++f) CHECK(matched[f] == 1);
  // The summed weight is the surface area; a noise-free scan has no noise, so the growing distance is
  // its floor, 1 % of r_eq.
  CHECK(std::abs(seg.total_weight - box.surface_area()) < 1e-12 * box.surface_area());
  CHECK(seg.noise < 1e-9 * box.r_eq());
  CHECK(seg.distance == Approx(0.01 * box.r_eq()).epsilon(1e-12));
  // Bookkeeping: one cell per triangle, regions and cells agree.
  REQUIRE(seg.sample_cell.size() == mesh.triangles.size());
  for (size_t r = 0; r < seg.regions.size(); ++r)
    for (int c : seg.regions[r].cells) CHECK(seg.cell_region[c] == static_cast<int>(r));
}

TEST_CASE("segment_planes: the noise estimate follows the surface noise", "[convert][scan]") {
  // Gaussian noise sigma on the vertices of a flat triangulation: over a triangle's area the offset
  // u z_a + v z_b + w z_c has mean square (z_a^2 + z_b^2 + z_c^2 + (z_a + z_b + z_c)^2) / 12, which is
  // sigma^2 / 2 on average. The estimate takes the flattest quarter of the neighbourhoods, so it lies a
  // little under sigma / sqrt(2), and it is linear in sigma.
  const ConvexPolyhedron box = test::box(kBoxHalf, kBoxCentre);
  double estimate[2];
  for (int k = 0; k < 2; ++k) {
    scan::TriangleMesh mesh = test::exact_scan(box, 20);
    Rng rng(5);
    const double sigma = (k + 1) * 1e-3 * box.r_eq();
    for (Vec3& v : mesh.vertices) v += sigma * standard_normal_vec3(rng);
    const scan::Segmentation seg = test::segment(mesh, box.r_eq());
    CHECK(seg.regions.size() == 6);
    estimate[k] = seg.noise / (sigma / std::sqrt(2.0));
    CHECK(estimate[k] > 0.6);
    CHECK(estimate[k] < 1.0);
  }
  CHECK(estimate[1] == Approx(estimate[0]).epsilon(0.05));
}
