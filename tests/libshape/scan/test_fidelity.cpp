// The fidelity measures on cases computed by hand: distances to a cube's boundary, and a cube's scan
// against a larger cube (every scan vertex, and the cube's corners, at a known distance).
#include <catch2/catch.hpp>

#include "ballast/shape/scan/fidelity.h"
#include "convert_support.h"

using namespace ballast;

TEST_CASE("distance_to_boundary: inside, on and outside a cube", "[convert][scan]") {
  const ConvexPolyhedron cube = test::box(Vec3::Ones());  // [-1, 1]^3
  CHECK(scan::distance_to_boundary(cube, Vec3(0, 0, 0)) == Approx(1.0));
  CHECK(scan::distance_to_boundary(cube, Vec3(0.5, 0.1, -0.2)) == Approx(0.5));
  CHECK(scan::distance_to_boundary(cube, Vec3(1, 0.3, 0.2)) == Approx(0.0).margin(1e-15));
  CHECK(scan::distance_to_boundary(cube, Vec3(3, 0.2, -0.4)) == Approx(2.0));          // beyond a face
  CHECK(scan::distance_to_boundary(cube, Vec3(2, 2, 0.5)) == Approx(std::sqrt(2.0)));  // beyond an edge
  CHECK(scan::distance_to_boundary(cube, Vec3(-2, 2, -2)) == Approx(std::sqrt(3.0)));  // beyond a corner
}

TEST_CASE("measure_fidelity: a cube's scan against a larger cube", "[convert][scan]") {
  // Every vertex of the scan of [-1, 1]^3 lies 0.1 inside the boundary of [-1.1, 1.1]^3 (its nearest
  // face is parallel to its own), so the rms and the scan-to-polyhedron maximum are 0.1; the farthest
  // points of the polyhedron from the scan are its corners, 0.1 sqrt(3) from the scan's corners.
  const scan::TriangleMesh mesh = test::exact_scan(test::box(Vec3::Ones()), 8);
  const ConvexPolyhedron larger = test::box(Vec3::Constant(1.1));
  const scan::Fidelity both = scan::measure_fidelity(mesh, larger);
  CHECK(both.rms == Approx(0.1).epsilon(1e-9));
  CHECK(both.scan_to_poly_max == Approx(0.1).epsilon(1e-9));
  CHECK(both.poly_to_scan_max == Approx(0.1 * std::sqrt(3.0)).epsilon(1e-9));
  CHECK(both.hausdorff == Approx(0.1 * std::sqrt(3.0)).epsilon(1e-9));
  const scan::Fidelity one_way = scan::measure_fidelity(mesh, larger, 0);
  CHECK(one_way.rms == Approx(0.1).epsilon(1e-9));
  CHECK(one_way.poly_to_scan_max == 0);
  CHECK(one_way.hausdorff == Approx(0.1).epsilon(1e-9));
}

TEST_CASE("measure_fidelity: points of a cloud weigh one each", "[convert][scan]") {
  scan::TriangleMesh cloud;
  cloud.vertices = {{0.9, 0, 0}, {0, 0.8, 0}, {0, 0, -0.7}, {-0.6, 0.1, 0}};  // 0.1 .. 0.4 inside the cube
  const scan::Fidelity f = scan::measure_fidelity(cloud, test::box(Vec3::Ones()), 0);
  CHECK(f.rms == Approx(std::sqrt((0.01 + 0.04 + 0.09 + 0.16) / 4)));
  CHECK(f.scan_to_poly_max == Approx(0.4));
}
