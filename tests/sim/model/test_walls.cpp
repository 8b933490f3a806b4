// Walls as exact solids (walls.h): the prism tube's and its cap's facets, the solids behind them
// filling the wall without gaps or overlaps at their shared edges, and the force on a rock pressed
// into a shared edge.
#include <catch2/catch.hpp>

#include "ballast/sim/sim_error.h"
#include "sim_fixtures.h"

using namespace ballast;
using namespace ballast::sim;
using namespace ballast::sim::test;

namespace {

constexpr double kR = 0.075, kH = 0.3, kT = 0.05;  // corner radius, height, wall thickness (m)
constexpr int kN = 10;                             // sides

double apothem() { return kR * std::cos(M_PI / kN); }
// Area of the regular kN-gon with apothem p.
double polygon_area(double p) { return kN * p * p * std::tan(M_PI / kN); }

double area(const Facet& f) { return 0.5 * (f.v[1] - f.v[0]).cross(f.v[2] - f.v[0]).norm(); }

// The tube's inner space: the prism of apothem `p` from z0 to z1 (side k's outward normal at angle
// (k + 1/2) 2π/kN, between the corners k and k + 1).
ConvexPolyhedron prism(double p, double z0, double z1) {
  std::vector<Plane> planes{{Vec3::UnitZ(), z1}, {-Vec3::UnitZ(), -z0}};
  for (int k = 0; k < kN; ++k) {
    const double t = 2.0 * M_PI * (k + 0.5) / kN;
    planes.push_back({Vec3(std::cos(t), std::sin(t), 0.0), p});
  }
  return ConvexPolyhedron::from_halfspaces(planes);
}

double overlap_volume(const ConvexPolyhedron& a, const ConvexPolyhedron& b) {
  const auto o = intersection_polyhedron(a, b);
  return o ? o->volume() : 0.0;
}

std::vector<Facet> tube_and_cap() {
  auto f = prism_tube_facets(kR, kH, kN, 0.0);
  const auto cap = prism_cap_facets(kR, kN, 0.0, true);
  f.insert(f.end(), cap.begin(), cap.end());
  return f;
}

// The force on a cube of side `a` (its faces along `frame`'s axes, centred at `centre`) after one
// step against the solids of `facets`, without gravity: on the first step there is no shear, so the
// force is the normal law's k_v V over each contact.
Vec3 pressed_force(const std::vector<Facet>& facets, const Mat3& frame, const Vec3& centre, double a) {
  World w;
  const int rock = w.materials.add(material("rock", 2e9, 4e5, 30.0));
  Material st = material("steel", 2e9, 4e5, 30.0);
  st.crushable = false;
  const int steel = w.materials.add(st);
  add_facets(w, facets, steel, kT);
  const int cube_body = add_rock(w, cube(a, Vec3::Constant(-0.5 * a)).transformed(frame, centre), rock);
  EngineSettings s;
  s.gravity_m_s2.setZero();
  Simulation sim(std::move(w), s);
  sim.step();
  return sim.world().bodies[cube_body].force;
}

}  // namespace

TEST_CASE("prism_tube_facets: two triangles per side on the corner circle, facing the axis, of the sides' area",
          "[sim][walls]") {
  const double z0 = 0.02;
  const auto f = prism_tube_facets(kR, kH, kN, z0);
  REQUIRE(f.size() == 2 * kN);
  double total = 0.0;
  for (std::size_t i = 0; i < f.size(); ++i) {
    INFO("facet " << i);
    for (const Vec3& v : f[i].v) {
      CHECK(std::hypot(v.x(), v.y()) == Approx(kR).epsilon(1e-14));
      CHECK((v.z() == z0 || v.z() == z0 + kH));
    }
    // Side k's triangles face the axis along the inward normal at the side's middle angle.
    const double t = 2.0 * M_PI * (static_cast<double>(i / 2) + 0.5) / kN;
    const Vec3 inward(-std::cos(t), -std::sin(t), 0.0);
    CHECK((f[i].normal() - inward).norm() < 1e-12);
    total += area(f[i]);
  }
  CHECK(total == Approx(kN * 2.0 * kR * std::sin(M_PI / kN) * kH).epsilon(1e-12));
  CHECK(f[0].v[0].isApprox(Vec3(kR, 0.0, z0)));  // the first corner at angle 0
  CHECK_THROWS_AS(prism_tube_facets(0.0, kH, kN), InputError);
  CHECK_THROWS_AS(prism_tube_facets(kR, -1.0, kN), InputError);
  CHECK_THROWS_AS(prism_tube_facets(kR, kH, 2), InputError);
}

TEST_CASE("prism_cap_facets: the polygon's area, facing up or down, its rim on the tube's bottom edges",
          "[sim][walls]") {
  const auto tube = prism_tube_facets(kR, kH, kN, 0.0);
  for (bool up : {true, false}) {
    const auto cap = prism_cap_facets(kR, kN, 0.0, up);
    REQUIRE(cap.size() == kN);
    double total = 0.0;
    for (const Facet& c : cap) {
      CHECK((c.normal() - (up ? Vec3::UnitZ() : Vec3(-Vec3::UnitZ()))).norm() < 1e-12);
      total += area(c);
      // Its rim edge (the two vertices off the axis) is one of the tube's bottom edges, exactly.
      std::vector<Vec3> rim;
      for (const Vec3& v : c.v)
        if (v.norm() > 0.0) rim.push_back(v);
      REQUIRE(rim.size() == 2);
      int found = 0;
      for (const Facet& t : tube)
        for (int e = 0; e < 3; ++e) {
          const Vec3 &p = t.v[e], &q = t.v[(e + 1) % 3];
          found += (p == rim[0] && q == rim[1]) || (p == rim[1] && q == rim[0]);
        }
      CHECK(found == 1);
    }
    CHECK(total == Approx(0.5 * kN * kR * kR * std::sin(2.0 * M_PI / kN)).epsilon(1e-12));
  }
}

TEST_CASE("the solids of a tube and its cap fill the wall exactly: no gap and no overlap at their shared edges",
          "[sim][walls]") {
  const auto solids = facet_solids(tube_and_cap(), kT);
  REQUIRE(solids.size() == 3 * kN);
  // Shared edges are cut on the bisecting planes, so the solids make up the cup between the tube's
  // inner prism and the prism kT further out, closed kT below the floor: side corners radial, the
  // rim at 45°, the top (an edge of no other facet) square.
  const double a = apothem();
  const double cup = polygon_area(a + kT) * (kH + kT) - polygon_area(a) * kH;
  const ConvexPolyhedron inner = prism(a, 0.0, kH), outer = prism(a + kT, -kT, kH);
  double total = 0.0;
  for (std::size_t i = 0; i < solids.size(); ++i) {
    INFO("solid " << i);
    total += solids[i].volume();
    CHECK(overlap_volume(solids[i], inner) < 1e-12 * cup);
    CHECK(overlap_volume(solids[i], outer) == Approx(solids[i].volume()).epsilon(1e-12));
    for (std::size_t j = i + 1; j < solids.size(); ++j) CHECK(overlap_volume(solids[i], solids[j]) < 1e-12 * cup);
  }
  // Inside the cup, pairwise disjoint, and as large as it: they fill it.
  CHECK(total == Approx(cup).epsilon(1e-12));
}

TEST_CASE("a rock anywhere in the wall overlaps the facet solids by exactly its volume outside the tube",
          "[sim][walls]") {
  const auto solids = facet_solids(tube_and_cap(), kT);
  const ConvexPolyhedron inner = prism(apothem(), 0.0, kH);
  Rng rng(31);
  int across = 0;  // rocks that overlap more than one solid: those cross a shared edge
  for (int k = 0; k < 60; ++k) {
    const double size = 0.004 + 0.01 * uniform01(rng);
    const auto shape = random_tangent_polyhedron(rng, 8 + k % 9, Vec3(size, 0.7 * size, 0.5 * size));
    // Near the wall (across corners, the rim and the top edge as often as not): within 15 mm of the
    // inner surface, inside the outer one.
    const double angle = 2.0 * M_PI * uniform01(rng), r = apothem() - 0.015 + 0.03 * uniform01(rng);
    const double z = k % 3 == 0   ? -0.01 + 0.03 * uniform01(rng)
                     : k % 3 == 1 ? kH - 0.02 + 0.02 * uniform01(rng)
                                  : kH * uniform01(rng);
    const ConvexPolyhedron rock =
        shape.transformed(random_rotation(rng).toRotationMatrix(), Vec3(r * std::cos(angle), r * std::sin(angle), z));
    double in_solids = 0.0;
    int touched = 0;
    for (const auto& s : solids) {
      const double v = overlap_volume(rock, s);
      in_solids += v;
      touched += v > 0.0;
    }
    across += touched > 1;
    // The part above the tube's top (z > kH) is outside the wall as well as outside the tube.
    const double outside =
        rock.volume() - overlap_volume(rock, inner) - overlap_volume(rock, prism(apothem() + kT, kH, 1.0));
    INFO("rock " << k << " at r = " << r << ", z = " << z << ", touching " << touched << " solids");
    CHECK(in_solids == Approx(outside).epsilon(1e-9).margin(1e-12 * rock.volume()));
  }
  CHECK(across > 20);
}

TEST_CASE(
    "a rock pressed into a shared edge gets the same force as one pressed into a facet's middle at the same depth",
    "[sim][walls]") {
  const double a = 0.01, depth = 0.0005;
  const double kv = 1e9;  // rock and steel of 2e9 in series
  const double expected = kv * a * a * depth;
  SECTION("a floor of two triangles, pressed on their shared diagonal") {
    const auto floor = square_facets(Vec3::Zero(), Vec3::UnitZ(), 0.2);
    for (double turn : {0.0, 0.4}) {
      const Mat3 frame = Eigen::AngleAxisd(turn, Vec3::UnitZ()).toRotationMatrix();
      const double z = 0.5 * a - depth;
      // Each triangle's centroid is 24 mm from the diagonal; the square's centre is on it.
      auto at = [&](const Facet& f) {
        return Vec3((f.v[0] + f.v[1] + f.v[2]).x() / 3.0, (f.v[0] + f.v[1] + f.v[2]).y() / 3.0, z);
      };
      const Vec3 middle = pressed_force(floor, frame, at(floor[0]), a);
      const Vec3 other = pressed_force(floor, frame, at(floor[1]), a);
      const Vec3 edge = pressed_force(floor, frame, Vec3(0.0, 0.0, z), a);
      INFO("turned " << turn << " rad");
      CHECK(middle.z() == Approx(expected).epsilon(1e-9));
      CHECK(other.z() == Approx(expected).epsilon(1e-9));
      CHECK(edge.z() == Approx(expected).epsilon(1e-9));
      CHECK(edge.head<2>().norm() < 1e-9 * expected);
    }
  }
  SECTION("a side of the tube, pressed on the diagonal between its two triangles") {
    const auto tube = prism_tube_facets(kR, kH, kN, 0.0);
    // Side 0 spans the corners at angles 0 and 2π/kN; its inward normal is at angle π/kN, reversed.
    const double t = M_PI / kN;
    const Vec3 out(std::cos(t), std::sin(t), 0.0), along(-std::sin(t), std::cos(t), 0.0);
    Mat3 frame;
    frame << out, along, Vec3::UnitZ();
    const double r = apothem() - 0.5 * a + depth, side = 2.0 * kR * std::sin(M_PI / kN);
    // The two triangles share the diagonal from the side's lower first corner to its upper second one,
    // through the side's centre; a fifth of the side's width past the centre towards the second
    // corner, at a sixth of the height, lies inside the lower triangle (the diagonal passes a third
    // of the width the other way there).
    REQUIRE(tube[1].v[0] == tube[0].v[0]);
    REQUIRE(tube[1].v[2] == tube[0].v[1]);
    CHECK((0.5 * (tube[0].v[0] + tube[0].v[1]) - (apothem() * out + 0.5 * kH * Vec3::UnitZ())).norm() < 1e-15);
    const Vec3 centre = r * out + 0.5 * kH * Vec3::UnitZ();
    const Vec3 inside = r * out + 0.2 * side * along + (kH / 6.0) * Vec3::UnitZ();
    const Vec3 edge = pressed_force(tube, frame, centre, a);
    const Vec3 middle = pressed_force(tube, frame, inside, a);
    CHECK(-middle.dot(out) == Approx(expected).epsilon(1e-9));
    CHECK(-edge.dot(out) == Approx(expected).epsilon(1e-9));
    CHECK((edge + expected * out).norm() < 1e-9 * expected);
  }
}

TEST_CASE("facet solids refuse a facet without area and a thickness that is not positive", "[sim][walls]") {
  const Facet line{{Vec3::Zero(), Vec3::UnitX(), 2.0 * Vec3::UnitX()}};
  CHECK_THROWS_WITH(facet_solids({line}, 0.01), Catch::Contains("wall facet with no area"));
  CHECK_THROWS_WITH(facet_solids(square_facets(Vec3::Zero(), Vec3::UnitZ(), 1.0), 0.0),
                    Catch::Contains("wall thickness: expected a positive length"));
  CHECK_THROWS_AS(square_facets(Vec3::Zero(), Vec3::UnitZ(), -1.0), InputError);
}
