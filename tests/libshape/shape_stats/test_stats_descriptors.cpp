// Per-rock shape descriptors on shapes with known answers (cube, box, regular tetrahedron and
// octahedron, triangular prism), the small-face filter, and invariants on random rocks.
#include <catch2/catch.hpp>
#include <cmath>

#include "ballast/shape/shape_stats/descriptors.h"
#include "shape_fixtures.h"

using namespace ballast;
using ballast::test::rel;

namespace {

constexpr double kTol = 1e-12;

// Equilateral triangle of side s in the xy-plane, extruded along z by h.
ConvexPolyhedron triangular_prism(double s, double h) {
  const double r = s / std::sqrt(3.0);  // circumradius
  std::vector<Vec3> v;
  for (double z : {0.0, h})
    for (int k = 0; k < 3; ++k) v.emplace_back(r * std::cos(2 * M_PI * k / 3), r * std::sin(2 * M_PI * k / 3), z);
  return ConvexPolyhedron::from_points(v);
}

double deg(double rad) { return rad * 180.0 / M_PI; }

// Every value of `values` equals `expected` (relative or, near zero, absolute tolerance).
void all_equal(const std::vector<double>& values, double expected, double tol = 1e-10) {
  for (double x : values) REQUIRE(std::abs(x - expected) <= tol * std::max(1.0, std::abs(expected)));
}

// Counts of each value rounded to 1e-6 degrees (for mixed angle sets).
size_t count_near(const std::vector<double>& values, double expected) {
  size_t n = 0;
  for (double x : values) n += std::abs(x - expected) < 1e-9;
  return n;
}

double sphericity(double V, double A) { return std::cbrt(M_PI) * std::pow(6 * V, 2.0 / 3.0) / A; }

}  // namespace

TEST_CASE("stats: cube descriptors are exact", "[stats]") {
  const double a = 0.03;
  PooledValues p;
  const RockDescriptors d = describe_rock(test::cube(a, Vec3(0.1, -0.2, 0.3)), {}, &p);
  CHECK(d.faces == 6);
  CHECK(d.vertices == 8);
  CHECK(d.edges == 12);
  CHECK(d.faces_filtered == 6);
  CHECK(d.vertices_filtered == 8);
  CHECK(d.edges_filtered == 12);
  CHECK(rel(d.volume_m3, a * a * a) < kTol);
  CHECK(rel(d.surface_area_m2, 6 * a * a) < kTol);
  CHECK(rel(d.r_eq_m, std::cbrt(3 * a * a * a / (4 * M_PI))) < kTol);
  CHECK(rel(d.sphericity, std::cbrt(M_PI / 6.0)) < kTol);  // pi^(1/3) 6^(2/3) / 6
  REQUIRE(p.face_area_m2.size() == 6);
  all_equal(p.face_area_m2, a * a);
  all_equal(p.face_area_fraction, 1.0 / 6.0);
  REQUIRE(p.face_angle_rad.size() == 24);
  all_equal(p.face_angle_rad, M_PI / 2);
  REQUIRE(p.dihedral_angle_rad.size() == 12);
  all_equal(p.dihedral_angle_rad, M_PI / 2);
  CHECK(std::abs(d.sot_F1 - 1.0 / 3) < kTol);
  CHECK(std::abs(d.sot_F2 - 1.0 / 3) < kTol);
  CHECK(std::abs(d.sot_F3 - 1.0 / 3) < kTol);
  CHECK(d.sieve_size_m == d.box_I_m);
  CHECK(rel(d.mean_face_area_m2, a * a) < kTol);
}

TEST_CASE("stats: box descriptors are exact, in any orientation", "[stats]") {
  const double a = 0.04, b = 0.025, c = 0.01;  // L, I, S
  Rng rng(7);
  for (int turn = 0; turn < 5; ++turn) {
    const ConvexPolyhedron rock = test::box(a, b, c).transformed(
        turn == 0 ? Mat3::Identity() : random_rotation(rng).toRotationMatrix(), Vec3(0.5, -1, 2));
    PooledValues p;
    const RockDescriptors d = describe_rock(rock, {}, &p);
    const double A = 2 * (a * b + b * c + a * c);
    CHECK(d.faces_filtered == 6);
    CHECK(d.vertices_filtered == 8);
    CHECK(rel(d.L_m, a) < 1e-9);
    CHECK(rel(d.I_m, b) < 1e-9);
    CHECK(rel(d.S_m, c) < 1e-9);
    CHECK(rel(d.elongation, b / a) < 1e-9);
    CHECK(rel(d.flatness, c / b) < 1e-9);
    CHECK(rel(d.L_over_S, a / c) < 1e-9);
    CHECK(rel(d.box_L_m, a) < 1e-9);
    CHECK(rel(d.box_I_m, b) < 1e-9);
    CHECK(rel(d.box_S_m, c) < 1e-9);
    CHECK(d.sieve_size_m == d.box_I_m);
    CHECK(rel(d.sphericity, sphericity(a * b * c, A)) < kTol);
    // Surface-orientation tensor: F = diag(2bc, 2ac, 2ab) / A, and its indices are Zingg's ratios.
    CHECK(rel(d.sot_F1, 2 * a * b / A) < 1e-10);
    CHECK(rel(d.sot_F2, 2 * a * c / A) < 1e-10);
    CHECK(rel(d.sot_F3, 2 * b * c / A) < 1e-10);
    CHECK(rel(d.sot_elongation, b / a) < 1e-10);
    CHECK(rel(d.sot_flatness, c / b) < 1e-10);
    CHECK(std::abs(d.sot_F1 + d.sot_F2 + d.sot_F3 - 1.0) < kTol);
    all_equal(p.face_angle_rad, M_PI / 2);
    all_equal(p.dihedral_angle_rad, M_PI / 2);
    CHECK(count_near(p.face_area_m2, a * b) == 2);
    CHECK(count_near(p.face_area_m2, b * c) == 2);
    CHECK(count_near(p.face_area_m2, a * c) == 2);
  }
}

TEST_CASE("stats: regular tetrahedron and octahedron descriptors are exact", "[stats]") {
  const double a = 0.02;
  SECTION("tetrahedron") {
    PooledValues p;
    const RockDescriptors d = describe_rock(test::tetrahedron(a), {}, &p);
    CHECK((d.faces == 4 && d.vertices == 4 && d.edges == 6));
    CHECK((d.faces_filtered == 4 && d.vertices_filtered == 4 && d.edges_filtered == 6));
    const double V = a * a * a / (6 * std::sqrt(2.0)), A = std::sqrt(3.0) * a * a;
    CHECK(rel(d.volume_m3, V) < kTol);
    CHECK(rel(d.surface_area_m2, A) < kTol);
    CHECK(rel(d.sphericity, sphericity(V, A)) < kTol);
    CHECK(rel(d.sphericity, 0.6711) < 1e-4);  // the tabulated value
    all_equal(p.face_area_fraction, 0.25);
    REQUIRE(p.face_angle_rad.size() == 12);
    all_equal(p.face_angle_rad, M_PI / 3);
    REQUIRE(p.dihedral_angle_rad.size() == 6);
    all_equal(p.dihedral_angle_rad, std::acos(1.0 / 3.0));  // 70.53 degrees
    CHECK(std::abs(deg(p.dihedral_angle_rad[0]) - 70.528779) < 1e-6);
    for (double f : {d.sot_F1, d.sot_F2, d.sot_F3}) CHECK(std::abs(f - 1.0 / 3) < 1e-12);
    // Minimal-width box: the width between opposite edges a/sqrt(2); across it the outline is a square of side
    // a/sqrt(2).
    CHECK(rel(d.box_S_m, a / std::sqrt(2.0)) < 1e-9);
    CHECK(rel(d.box_I_m, a / std::sqrt(2.0)) < 1e-9);
    CHECK(rel(d.box_L_m, a / std::sqrt(2.0)) < 1e-9);
  }
  SECTION("octahedron") {
    PooledValues p;
    const RockDescriptors d = describe_rock(test::octahedron(a), {}, &p);
    CHECK((d.faces == 8 && d.vertices == 6 && d.edges == 12));
    CHECK((d.faces_filtered == 8 && d.vertices_filtered == 6 && d.edges_filtered == 12));
    const double V = std::sqrt(2.0) / 3 * a * a * a, A = 2 * std::sqrt(3.0) * a * a;
    CHECK(rel(d.volume_m3, V) < kTol);
    CHECK(rel(d.surface_area_m2, A) < kTol);
    CHECK(rel(d.sphericity, sphericity(V, A)) < kTol);
    CHECK(rel(d.sphericity, 0.8456) < 1e-4);
    all_equal(p.face_area_fraction, 0.125);
    REQUIRE(p.face_angle_rad.size() == 24);
    all_equal(p.face_angle_rad, M_PI / 3);
    REQUIRE(p.dihedral_angle_rad.size() == 12);
    all_equal(p.dihedral_angle_rad, std::acos(-1.0 / 3.0));  // 109.47 degrees
    for (double f : {d.sot_F1, d.sot_F2, d.sot_F3}) CHECK(std::abs(f - 1.0 / 3) < 1e-12);
    // Width between opposite faces a sqrt(2/3); across it a regular hexagon of circumradius a/sqrt(3):
    // minimal width a, extent across it 2a/sqrt(3).
    CHECK(rel(d.box_S_m, a * std::sqrt(2.0 / 3.0)) < 1e-9);
    CHECK(rel(d.box_I_m, a) < 1e-9);
    CHECK(rel(d.box_L_m, 2 * a / std::sqrt(3.0)) < 1e-9);
  }
}

TEST_CASE("stats: triangular prism descriptors are exact", "[stats]") {
  const double s = 0.02, h = 0.05;
  PooledValues p;
  const RockDescriptors d = describe_rock(triangular_prism(s, h), {}, &p);
  CHECK((d.faces == 5 && d.vertices == 6 && d.edges == 9));
  CHECK((d.faces_filtered == 5 && d.vertices_filtered == 6 && d.edges_filtered == 9));
  const double tri = std::sqrt(3.0) / 4 * s * s, A = 2 * tri + 3 * s * h, V = tri * h;
  CHECK(rel(d.volume_m3, V) < kTol);
  CHECK(rel(d.surface_area_m2, A) < kTol);
  CHECK(rel(d.sphericity, sphericity(V, A)) < kTol);
  CHECK(count_near(p.face_area_m2, tri) == 2);
  CHECK(count_near(p.face_area_m2, s * h) == 3);
  REQUIRE(p.face_angle_rad.size() == 18);
  CHECK(count_near(p.face_angle_rad, M_PI / 3) == 6);
  CHECK(count_near(p.face_angle_rad, M_PI / 2) == 12);
  REQUIRE(p.dihedral_angle_rad.size() == 9);
  CHECK(count_near(p.dihedral_angle_rad, M_PI / 3) == 3);  // between the rectangles
  CHECK(count_near(p.dihedral_angle_rad, M_PI / 2) == 6);
  // Orientation tensor: the three side normals 120 degrees apart give (3/2) s h in x and y.
  CHECK(rel(d.sot_F1, 1.5 * s * h / A) < 1e-10);
  CHECK(rel(d.sot_F2, 1.5 * s * h / A) < 1e-10);
  CHECK(rel(d.sot_F3, 2 * tri / A) < 1e-10);
  // The axis is the unique principal axis of least inertia: L = h. (Across it the inertia is
  // isotropic, so I and S along the principal axes depend on the solver's choice; the minimal-width
  // box is unique.)
  CHECK(rel(d.L_m, h) < 1e-9);
  CHECK(d.S_m >= std::sqrt(3.0) / 2 * s * (1 - 1e-9));
  CHECK(d.I_m <= s * (1 + 1e-9));
  CHECK(rel(d.box_L_m, h) < 1e-9);
  CHECK(rel(d.box_I_m, s) < 1e-9);
  CHECK(rel(d.box_S_m, std::sqrt(3.0) / 2 * s) < 1e-9);
}

TEST_CASE("stats: the small-face filter removes small faces and contracts short edges", "[stats]") {
  const double a = 0.03;
  // A cube with its (a, a, a) corner cut by x + y + z <= 3a - t: a triangle with legs t.
  auto cut_cube = [&](double t) {
    std::vector<Plane> planes;
    for (int k = 0; k < 3; ++k) {
      Plane lo, hi;
      lo.n = -Vec3::Unit(k), lo.d = 0.0;
      hi.n = Vec3::Unit(k), hi.d = a;
      planes.push_back(lo), planes.push_back(hi);
    }
    Plane corner;
    corner.n = Vec3(1, 1, 1).normalized();
    corner.d = (3 * a - t) / std::sqrt(3.0);
    planes.push_back(corner);
    return ConvexPolyhedron::from_halfspaces(planes);
  };
  SECTION("a small corner face is removed: the corner comes back") {
    const ConvexPolyhedron rock = cut_cube(0.1 * a);  // triangle area 0.0087 a^2: 0.14 % of the surface
    const RockDescriptors d = describe_rock(rock);
    CHECK((d.faces == 7 && d.vertices == 10 && d.edges == 15));
    CHECK((d.faces_filtered == 6 && d.vertices_filtered == 8 && d.edges_filtered == 12));
  }
  SECTION("a large corner face stays") {
    const RockDescriptors d = describe_rock(cut_cube(0.6 * a));  // 5 % of the surface, edges 0.85 a
    CHECK((d.faces_filtered == 7 && d.vertices_filtered == 10 && d.edges_filtered == 15));
  }
  SECTION("short edges alone: with no area limit, the tiny triangle's edges are contracted") {
    SmallFaceFilter f;
    f.min_face_area_fraction = 0.0;
    f.min_edge_length_ratio = 0.05;  // r_eq = 0.62 a: edges below 0.031 a; the triangle's are 0.028 a
    const RockDescriptors d = describe_rock(cut_cube(0.02 * a), f);
    CHECK((d.faces_filtered == 6 && d.vertices_filtered == 8 && d.edges_filtered == 12));
    f.min_edge_length_ratio = 0.0;  // no filter at all
    const RockDescriptors raw = describe_rock(cut_cube(0.02 * a), f);
    CHECK((raw.faces_filtered == 7 && raw.vertices_filtered == 10 && raw.edges_filtered == 15));
  }
  SECTION("the filter text states both thresholds") {
    const std::string t = SmallFaceFilter{}.text();
    CHECK(t.find("1 %") != std::string::npos);
    CHECK(t.find("0.05 r_eq") != std::string::npos);
  }
}

TEST_CASE("stats: invariants on random rocks", "[stats]") {
  Rng rng(11);
  const auto rocks = test::random_family(rng, 60);
  const SetDescriptors s = describe_set(rocks);
  REQUIRE(s.rocks.size() == rocks.size());
  size_t faces = 0, corners = 0, edges = 0;
  for (size_t i = 0; i < rocks.size(); ++i) {
    const RockDescriptors& d = s.rocks[i];
    faces += d.faces, corners += 2 * d.edges, edges += d.edges;
    CHECK(d.vertices - d.edges + d.faces == 2);
    CHECK(d.faces_filtered <= d.faces);
    CHECK(d.faces_filtered >= 4);
    CHECK(d.vertices_filtered >= 4);
    CHECK((d.L_m >= d.I_m && d.I_m >= d.S_m && d.S_m > 0));
    CHECK((d.box_L_m >= d.box_I_m && d.box_I_m >= d.box_S_m && d.box_S_m > 0));
    CHECK(d.box_S_m <= d.S_m * (1 + 1e-9));  // the minimal width is minimal
    CHECK((d.sphericity > 0 && d.sphericity < 1));
    CHECK(std::abs(d.sot_F1 + d.sot_F2 + d.sot_F3 - 1.0) < 1e-12);
    CHECK((d.sot_F1 >= d.sot_F2 && d.sot_F2 >= d.sot_F3 && d.sot_F3 > 0));
    // Invariant under rigid motions; ratios invariant and lengths homogeneous under scaling.
    const ConvexPolyhedron moved =
        rocks[i].transformed(random_rotation(rng).toRotationMatrix(), Vec3(1, 2, 3)).scaled(Vec3::Constant(2.0));
    const RockDescriptors m = describe_rock(moved);
    CHECK(rel(m.volume_m3, 8 * d.volume_m3) < 1e-9);
    CHECK(rel(m.sphericity, d.sphericity) < 1e-9);
    CHECK(rel(m.sot_flatness, d.sot_flatness) < 1e-8);
    CHECK(rel(m.box_I_m, 2 * d.box_I_m) < 1e-8);
    CHECK(m.faces_filtered == d.faces_filtered);
  }
  CHECK(s.pooled.face_area_m2.size() == faces);
  CHECK(s.pooled.face_angle_rad.size() == corners);
  CHECK(s.pooled.dihedral_angle_rad.size() == edges);
  // statistics(): every per-rock statistic has one value per rock, the pooled ones per face/corner/edge.
  for (const Statistic& st : s.statistics()) {
    INFO(st.name);
    if (!st.pooled) CHECK(st.values.size() == rocks.size());
    if (st.name == "face_angle_deg") CHECK(st.values.size() == corners);
    if (st.name == "dihedral_angle_deg") CHECK(st.values.size() == edges);
  }
  CHECK(rock_csv_header().size() == rock_csv_values(s.rocks[0]).size());
}

TEST_CASE("stats: an empty polyhedron is refused", "[stats]") {
  CHECK_THROWS_AS(describe_rock(ConvexPolyhedron()), GeometryError);
}

// On rocks with exactly parallel faces the antipode of a face is a tie; axis-aligned, the ties are
// exact to the bit (turned at random, rounding breaks them: test_stats_sieve_size.cpp).
TEST_CASE("stats: minimal-width box of a cube and of a box (parallel faces)", "[stats]") {
  const RockDescriptors c = describe_rock(test::cube(0.03));
  CHECK(rel(c.box_S_m, 0.03) < 1e-9);
  CHECK(rel(c.box_I_m, 0.03) < 1e-9);
  CHECK(rel(c.box_L_m, 0.03) < 1e-9);
  const RockDescriptors b = describe_rock(test::box(0.04, 0.025, 0.01));
  CHECK(rel(b.box_L_m, 0.04) < 1e-9);
  CHECK(rel(b.box_I_m, 0.025) < 1e-9);
  CHECK(rel(b.box_S_m, 0.01) < 1e-9);
}

TEST_CASE("stats: filtered counts equal the polyhedron rebuilt without the small faces", "[stats]") {
  // Independent route: ConvexPolyhedron::from_halfspaces on the large faces' planes (no edge contraction).
  Rng rng(12);
  SmallFaceFilter f;
  f.min_edge_length_ratio = 0.0;
  f.min_face_area_fraction = 0.03;
  int rebuilt = 0;
  for (const ConvexPolyhedron& rock : test::random_family(rng, 80)) {
    std::vector<Plane> kept;
    for (int i = 0; i < rock.num_faces(); ++i)
      if (rock.face_area(i) >= f.min_face_area_fraction * rock.surface_area()) kept.push_back(rock.planes()[i]);
    if (static_cast<int>(kept.size()) == rock.num_faces()) continue;
    ConvexPolyhedron regular;
    try {
      regular = ConvexPolyhedron::from_halfspaces(kept);
    } catch (const GeometryError&) {
      continue;  // unbounded without them: the fallback applies
    }
    if (regular.length_scale() > 3 * rock.length_scale()) continue;  // beyond the filter's box: fallback
    const RockDescriptors d = describe_rock(rock, f);
    CHECK(d.faces_filtered == regular.num_faces());
    CHECK(d.vertices_filtered == regular.num_vertices());
    CHECK(d.edges_filtered == regular.num_edges());
    ++rebuilt;
  }
  CHECK(rebuilt > 20);
}
