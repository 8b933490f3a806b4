// Construction, validation, mass properties and rigid maps of ConvexPolyhedron.
#include <catch2/catch.hpp>

#include "shape_fixtures.h"

using namespace ballast;
using namespace ballast::test;

TEST_CASE("analytic mass properties: cube, box, tetrahedron, octahedron", "[kernel]") {
  SECTION("cube") {
    const double a = 0.03;
    auto p = cube(a, Vec3(1, 2, 3));
    CHECK(p.num_faces() == 6);
    CHECK(p.num_vertices() == 8);
    CHECK(p.num_edges() == 12);
    // corners at 1.03 etc. are rounded, so the cube is a^3 only to about 1e-16 / a
    CHECK(rel(p.volume(), a * a * a) < 1e-13);
    CHECK((p.centroid() - Vec3(1, 2, 3) - Vec3::Constant(a / 2)).norm() < 1e-15);
    const double I = std::pow(a, 5) / 6.0;
    CHECK((p.mass().inertia - I * Mat3::Identity()).norm() < 1e-12 * I);
    CHECK(rel(p.surface_area(), 6 * a * a) < 1e-13);
    CHECK(rel(p.r_eq(), std::cbrt(3 * a * a * a / (4 * M_PI))) < 1e-14);
  }
  SECTION("box") {
    const double a = 0.04, b = 0.03, c = 0.01;
    auto p = box(a, b, c);
    const double V = a * b * c;
    CHECK(rel(p.volume(), V) < 1e-14);
    const Vec3 expected(V * (b * b + c * c) / 12, V * (a * a + c * c) / 12, V * (a * a + b * b) / 12);
    CHECK((p.mass().inertia.diagonal() - expected).norm() < 1e-12 * expected.norm());
    CHECK(std::abs(p.mass().inertia(0, 1)) < 1e-14 * expected.norm());
    // principal moments ascending; the largest about the shortest axis (z)
    CHECK(rel(p.mass().principal_moments(2), expected(2)) < 1e-12);
    CHECK(std::abs(std::abs(p.mass().principal_axes.col(2).z()) - 1.0) < 1e-12);
  }
  SECTION("regular tetrahedron") {
    const double a = 0.02;
    auto p = tetrahedron(a);
    CHECK(p.num_faces() == 4);
    const double V = a * a * a / (6 * std::sqrt(2.0));
    CHECK(rel(p.volume(), V) < 1e-13);
    const double I = V * a * a / 20.0;  // isotropic about the centroid
    CHECK((p.mass().inertia - I * Mat3::Identity()).norm() < 1e-12 * I);
    CHECK(p.centroid().norm() < 1e-16);
  }
  SECTION("regular octahedron") {
    const double a = 0.02;
    auto p = octahedron(a);
    CHECK(p.num_faces() == 8);
    CHECK(p.num_vertices() == 6);
    const double V = std::sqrt(2.0) / 3.0 * a * a * a;
    CHECK(rel(p.volume(), V) < 1e-13);
    const double I = V * a * a / 10.0;
    CHECK((p.mass().inertia - I * Mat3::Identity()).norm() < 1e-12 * I);
  }
}

TEST_CASE("random polyhedra: Euler, two volume methods, inertia SPD", "[kernel]") {
  Rng rng(20261213);
  for (const auto& p : random_family(rng, 400)) {
    INFO("faces " << p.num_faces() << " size " << p.length_scale());
    CHECK(p.num_vertices() - p.num_edges() + p.num_faces() == 2);
    CHECK(rel(p.volume(), p.volume_by_divergence()) < 1e-12);
    const Mat3& I = p.mass().inertia;
    CHECK((I - I.transpose()).norm() <= 1e-14 * I.norm());
    CHECK(p.mass().principal_moments(0) > 0.0);
    // triangle inequality of principal moments holds for any body
    CHECK(p.mass().principal_moments(0) + p.mass().principal_moments(1) >= p.mass().principal_moments(2) * (1 - 1e-12));
    for (const Vec3& v : p.vertices()) CHECK(p.max_plane_distance(v) <= 1e-9 * p.length_scale());
  }
}

TEST_CASE("from_points merges coplanar hull triangles and ignores interior points", "[kernel]") {
  std::vector<Vec3> pts;
  for (int i = 0; i < 8; ++i) pts.emplace_back(i & 1, (i >> 1) & 1, (i >> 2) & 1);
  pts.emplace_back(0.5, 0.5, 0.5);  // interior
  pts.emplace_back(0.5, 0.5, 0.0);  // on a face
  pts.emplace_back(0.5, 0.0, 0.0);  // on an edge
  auto p = ConvexPolyhedron::from_points(pts);
  CHECK(p.num_faces() == 6);
  CHECK(p.num_vertices() == 8);
  CHECK(rel(p.volume(), 1.0) < 1e-15);
}

TEST_CASE("from_halfspaces: cube, redundant planes, errors", "[kernel]") {
  std::vector<Plane> planes{{Vec3::UnitX(), 1}, {-Vec3::UnitX(), 1}, {Vec3::UnitY(), 1},
                            {-Vec3::UnitY(), 1}, {Vec3::UnitZ(), 1}, {-Vec3::UnitZ(), 1}};
  planes.push_back({Vec3(1, 1, 1), 10});        // redundant
  planes.push_back({Vec3(0, 0, 2), 2});         // duplicate of z <= 1, unnormalised
  auto p = ConvexPolyhedron::from_halfspaces(planes);
  CHECK(p.num_faces() == 6);
  CHECK(rel(p.volume(), 8.0) < 1e-14);
  for (const Vec3& v : p.vertices()) CHECK((v.cwiseAbs() - Vec3::Ones()).norm() < 1e-14);

  std::vector<Plane> open{{Vec3::UnitX(), 1}, {-Vec3::UnitX(), 1}, {Vec3::UnitY(), 1}, {-Vec3::UnitY(), 1}, {Vec3::UnitZ(), 1}};
  CHECK_THROWS_WITH(ConvexPolyhedron::from_halfspaces(open), Catch::Contains("at least 4") || Catch::Contains("unbounded"));
  open.push_back({Vec3(0, 1, 1), 5});
  CHECK_THROWS_WITH(ConvexPolyhedron::from_halfspaces(open), Catch::Contains("unbounded"));
  auto empty = planes;
  empty.push_back({-Vec3::UnitX(), -2});  // x >= 2
  CHECK_THROWS_WITH(ConvexPolyhedron::from_halfspaces(empty), Catch::Contains("empty"));
  auto flat = planes;
  flat.push_back({-Vec3::UnitZ(), -1});  // z >= 1: only the face z = 1 is left
  CHECK_THROWS_WITH(ConvexPolyhedron::from_halfspaces(flat), Catch::Contains("no volume"));
  auto nan = planes;
  nan[2].d = std::nan("");
  CHECK_THROWS_WITH(ConvexPolyhedron::from_halfspaces(nan), Catch::Contains("NaN"));
  auto zero = planes;
  zero[1].n = Vec3::Zero();
  CHECK_THROWS_WITH(ConvexPolyhedron::from_halfspaces(zero), Catch::Contains("zero normal"));
}

TEST_CASE("bad point input gives its own error", "[kernel][errors]") {
  std::vector<Vec3> three{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  CHECK_THROWS_WITH(ConvexPolyhedron::from_points(three), Catch::Contains("at least 4 points"));
  std::vector<Vec3> coplanar{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 1, 0}, {0.3, 0.2, 0}};
  CHECK_THROWS_WITH(ConvexPolyhedron::from_points(coplanar), Catch::Contains("coplanar"));
  std::vector<Vec3> collinear{{0, 0, 0}, {1, 0, 0}, {2, 0, 0}, {3, 0, 0}};
  CHECK_THROWS_WITH(ConvexPolyhedron::from_points(collinear), Catch::Contains("collinear"));
  std::vector<Vec3> same(5, Vec3(1, 2, 3));
  CHECK_THROWS_WITH(ConvexPolyhedron::from_points(same), Catch::Contains("coincide"));
  std::vector<Vec3> nan{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, std::nan("")}};
  CHECK_THROWS_WITH(ConvexPolyhedron::from_points(nan), Catch::Contains("point 3") && Catch::Contains("NaN"));
  std::vector<Vec3> inf{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, INFINITY}};
  CHECK_THROWS_WITH(ConvexPolyhedron::from_points(inf), Catch::Contains("infinite"));
}

TEST_CASE("bad mesh input names the first violation", "[kernel][errors]") {
  std::vector<Vec3> v;
  for (int i = 0; i < 8; ++i) v.emplace_back(i & 1, (i >> 1) & 1, (i >> 2) & 1);
  const std::vector<std::vector<int>> good{{0, 4, 6, 2}, {1, 3, 7, 5}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 2, 3, 1}, {4, 5, 7, 6}};
  REQUIRE_NOTHROW(ConvexPolyhedron::from_mesh(v, good));

  auto flipped = good;
  std::reverse(flipped[3].begin(), flipped[3].end());
  CHECK_THROWS_WITH(ConvexPolyhedron::from_mesh(v, flipped), Catch::Contains("same way") && Catch::Contains("winding"));

  auto inward = good;
  for (auto& f : inward) std::reverse(f.begin(), f.end());
  CHECK_THROWS_WITH(ConvexPolyhedron::from_mesh(v, inward), Catch::Contains("clockwise"));

  auto open = good;
  open.pop_back();
  CHECK_THROWS_WITH(ConvexPolyhedron::from_mesh(v, open), Catch::Contains("not closed") || Catch::Contains("not used"));

  auto out_of_range = good;
  out_of_range[0][1] = 8;
  CHECK_THROWS_WITH(ConvexPolyhedron::from_mesh(v, out_of_range), Catch::Contains("face 0 refers to vertex 8"));

  auto bent = v;
  bent[7] += Vec3(0.1, 0.1, 0.1);  // corner pulled out: faces through it are no longer planar
  CHECK_THROWS_WITH(ConvexPolyhedron::from_mesh(bent, good), Catch::Contains("not planar"));

  // A non-convex but closed, planar-faced solid: a cube with its top face pushed in as a pyramid.
  auto dent = v;
  dent.emplace_back(0.5, 0.5, 0.7);
  std::vector<std::vector<int>> dented{{0, 4, 6, 2}, {1, 3, 7, 5}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 2, 3, 1},
                                       {4, 5, 8}, {5, 7, 8}, {7, 6, 8}, {6, 4, 8}};
  CHECK_THROWS_WITH(ConvexPolyhedron::from_mesh(dent, dented), Catch::Contains("not convex"));

  auto nan = v;
  nan[2].y() = std::nan("");
  CHECK_THROWS_WITH(ConvexPolyhedron::from_mesh(nan, good), Catch::Contains("vertex 2") && Catch::Contains("NaN"));

  CHECK_THROWS_WITH(ConvexPolyhedron::from_mesh({v[0], v[1], v[2]}, {{0, 1, 2}}), Catch::Contains("at least 4"));
}

TEST_CASE("triangulated input is merged into polygon faces", "[kernel]") {
  std::vector<Vec3> v;
  for (int i = 0; i < 8; ++i) v.emplace_back(i & 1, (i >> 1) & 1, (i >> 2) & 1);
  std::vector<std::vector<int>> tri{{0, 4, 6}, {0, 6, 2}, {1, 3, 7}, {1, 7, 5}, {0, 1, 5}, {0, 5, 4},
                                    {2, 6, 7}, {2, 7, 3}, {0, 2, 3}, {0, 3, 1}, {4, 5, 7}, {4, 7, 6}};
  auto p = ConvexPolyhedron::from_mesh(v, tri);
  CHECK(p.num_faces() == 6);
  CHECK(p.num_edges() == 12);
}

TEST_CASE("rigid transforms keep mass properties and the principal frame", "[kernel]") {
  Rng rng(7);
  for (const auto& p : random_family(rng, 50)) {
    const Mat3 R = random_rotation(rng).toRotationMatrix();
    const Vec3 t(0.3, -0.2, 0.1);
    auto q = p.transformed(R, t);
    CHECK(rel(q.volume(), p.volume()) < 1e-12);
    CHECK((q.centroid() - (R * p.centroid() + t)).norm() < 1e-12 * p.length_scale() + 1e-15);
    CHECK((q.mass().inertia - R * p.mass().inertia * R.transpose()).norm() < 1e-9 * p.mass().inertia.norm());
    Mat3 Rp;
    Vec3 tp;
    auto f = p.in_principal_frame(&Rp, &tp);
    CHECK(f.centroid().norm() < 1e-12 * p.length_scale());
    const Mat3& I = f.mass().inertia;
    CHECK(std::abs(I(0, 1)) + std::abs(I(0, 2)) + std::abs(I(1, 2)) < 1e-9 * I.norm());
    CHECK(I(0, 0) <= I(1, 1) * (1 + 1e-9));
    CHECK(I(1, 1) <= I(2, 2) * (1 + 1e-9));
  }
  auto c = cube(1.0);
  Mat3 reflect = Mat3::Identity();
  reflect(0, 0) = -1;
  CHECK_THROWS_WITH(c.transformed(reflect, Vec3::Zero()), Catch::Contains("not a rotation"));
  CHECK_THROWS_WITH(c.scaled(Vec3(1, 0, 1)), Catch::Contains("positive"));
}
