// The minimal-width box (sieve_size.h) against a brute-force one, on shapes made of exact ties turned
// and moved at random: boxes, cubes, prisms, the octahedron, and fragments cut through the centroid as
// crushing cuts them. Their parallel faces and edges are ties only up to rounding, which once gave a
// rotated 10 x 20 x 30 mm box sieve sizes of 10 or 15.3 mm and S = 0.
#include <catch2/catch.hpp>
#include <cmath>

#include "ballast/shape/generate/generator.h"
#include "ballast/shape/shape_stats/sieve_size.h"
#include "shape_fixtures.h"

using namespace ballast;
using ballast::test::rel;

namespace {

double width_along(const std::vector<Vec3>& points, const Vec3& unit) {
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (const Vec3& x : points) lo = std::min(lo, unit.dot(x)), hi = std::max(hi, unit.dot(x));
  return hi - lo;
}

// Independent of the Gauss-map walk: S is the least width over every face normal and every cross
// product of two edges (the only directions where the minimal width can be attained); across it, the
// least width of the projected outline over the directions through every two projected vertices, and
// the extent along that direction.
SieveBox brute_force_box(const ConvexPolyhedron& rock) {
  std::vector<Vec3> x;
  for (const Vec3& v : rock.vertices()) x.push_back(v - rock.centroid());
  SieveBox box;
  double s = std::numeric_limits<double>::infinity();
  auto consider = [&](const Vec3& unit) {
    const double w = width_along(x, unit);
    if (w < s) s = w, box.small_axis = unit;
  };
  for (const Plane& p : rock.planes()) consider(p.n.normalized());
  std::vector<Vec3> edges;
  for (int f = 0; f < rock.num_faces(); ++f)
    for (size_t k = 0; k < rock.face(f).size(); ++k)
      edges.push_back(x[rock.face(f)[(k + 1) % rock.face(f).size()]] - x[rock.face(f)[k]]);
  for (size_t a = 0; a < edges.size(); ++a)
    for (size_t b = 0; b < a; ++b) {
      const Vec3 c = edges[a].cross(edges[b]);
      if (c.norm() > 1e-6 * edges[a].norm() * edges[b].norm()) consider(c.normalized());
    }
  const Vec3 u = box.small_axis.unitOrthogonal(), v = box.small_axis.cross(u);
  std::vector<Eigen::Vector2d> q;
  for (const Vec3& p : x) q.emplace_back(u.dot(p), v.dot(p));
  double w2 = std::numeric_limits<double>::infinity(), l2 = 0.0;
  for (const auto& a : q)
    for (const auto& b : q) {
      if ((b - a).norm() < 1e-6 * rock.length_scale()) continue;
      const Eigen::Vector2d t = (b - a).normalized(), n(-t.y(), t.x());
      double nlo = std::numeric_limits<double>::infinity(), nhi = -nlo, tlo = nlo, thi = -nlo;
      for (const auto& p : q) {
        nlo = std::min(nlo, n.dot(p)), nhi = std::max(nhi, n.dot(p));
        tlo = std::min(tlo, t.dot(p)), thi = std::max(thi, t.dot(p));
      }
      if (nhi - nlo < w2) w2 = nhi - nlo, l2 = thi - tlo;
    }
  double e[3] = {s, w2, l2};
  std::sort(e, e + 3);
  box.small_m = e[0], box.intermediate_m = e[1], box.large_m = e[2];
  return box;
}

// The four pieces of the crushing split (split_in_four in sim/src/crush): two perpendicular planes
// through the centroid.
std::vector<ConvexPolyhedron> quarters(const ConvexPolyhedron& rock, const Vec3& n1, const Vec3& n2) {
  std::vector<ConvexPolyhedron> out;
  const Vec3 c = rock.centroid();
  const auto [a, b] = rock.cut({n1, n1.dot(c)});
  for (const auto& half : {a, b}) {
    const auto [p, q] = half->cut({n2, n2.dot(c)});
    out.push_back(*p), out.push_back(*q);
  }
  return out;
}

ConvexPolyhedron prism(int sides, double circumradius, double height) {
  std::vector<Vec3> v;
  for (double z : {0.0, height})
    for (int k = 0; k < sides; ++k)
      v.emplace_back(circumradius * std::cos(2 * M_PI * k / sides), circumradius * std::sin(2 * M_PI * k / sides), z);
  return ConvexPolyhedron::from_points(v);
}

struct Case {
  std::string name;
  ConvexPolyhedron shape;
  SieveBox expected;
};

// Shapes of exact ties, each with its minimal-width box: analytic where it is known, brute force otherwise.
std::vector<Case> tied_shapes(Rng& rng) {
  auto known = [](double s, double i, double l) {
    SieveBox b;
    b.small_m = s, b.intermediate_m = i, b.large_m = l;
    return b;
  };
  const ConvexPolyhedron box = test::box(0.01, 0.02, 0.03), cube = test::cube(0.02);
  std::vector<Case> out{
      {"box 10 x 20 x 30 mm", box, known(0.01, 0.02, 0.03)},
      {"cube 20 mm", cube, known(0.02, 0.02, 0.02)},
      {"octahedron", test::octahedron(0.02), known(0.02 * std::sqrt(2.0 / 3), 0.02, 0.04 / std::sqrt(3.0))},
      {"triangular prism", prism(3, 0.012, 0.05), {}},
      {"hexagonal prism", prism(6, 0.012, 0.03), {}}};
  const ConvexPolyhedron rock = random_tangent_polyhedron(rng, 14, Vec3(0.015, 0.01, 0.008));
  const Mat3 frame = random_rotation(rng).toRotationMatrix();
  const Vec3 diagonal1 = Vec3(1, 1, 0).normalized(), diagonal2 = Vec3(1, -1, 0).normalized();
  struct Cut {
    const char* name;
    Vec3 n1, n2;
  };
  for (const Cut& cut :
       {Cut{"planes along the faces", Vec3::UnitX(), Vec3::UnitY()},
        Cut{"planes along the diagonals", diagonal1, diagonal2}, Cut{"planes at random", frame.col(0), frame.col(1)}})
    for (const auto& [name, whole] : {std::pair{"box", box}, std::pair{"cube", cube}, std::pair{"rock", rock}}) {
      const auto pieces = quarters(whole, cut.n1, cut.n2);
      for (size_t k = 0; k < pieces.size(); ++k)
        out.push_back({std::string(name) + " quarter " + std::to_string(k) + ", " + cut.name, pieces[k], {}});
    }
  for (Case& c : out)
    if (c.expected.large_m == 0.0) c.expected = brute_force_box(c.shape);
  return out;
}

void check_box(const SieveBox& got, const SieveBox& expected, double scale, double tol) {
  CHECK(std::abs(got.small_m - scale * expected.small_m) <= tol * scale * expected.large_m);
  CHECK(std::abs(got.intermediate_m - scale * expected.intermediate_m) <= tol * scale * expected.large_m);
  CHECK(std::abs(got.large_m - scale * expected.large_m) <= tol * scale * expected.large_m);
}

}  // namespace

TEST_CASE("sieve size: the brute-force box agrees with the known boxes", "[stats][sieve]") {
  Rng rng(1);
  for (const Case& c : tied_shapes(rng)) {
    INFO(c.name);
    check_box(brute_force_box(c.shape), c.expected, 1.0, 1e-12);
  }
}

// Property: in any orientation, at any place and scale, the box of every tied shape is its own
// (rounding of coordinates up to 100 times the size away from the origin: about 1e-13).
TEST_CASE("sieve size: boxes, cubes, prisms and split fragments are exact in any orientation", "[stats][sieve]") {
  Rng rng(2);
  const std::vector<Case> cases = tied_shapes(rng);
  for (int turn = 0; turn < 100; ++turn)
    for (const Case& c : cases) {
      INFO(c.name << ", turn " << turn);
      const Mat3 rotation = random_rotation(rng).toRotationMatrix();
      const Vec3 at = uniform01_vec3(rng).cwiseProduct(Vec3(1, 1, 2)) - Vec3(0.5, 0.5, 0.0);
      const double scale = std::pow(10.0, 4 * uniform01(rng) - 2);  // 1/100 to 100 times
      const ConvexPolyhedron moved = c.shape.transformed(rotation, at).scaled(Vec3::Constant(scale));
      const SieveBox got = minimal_width_box(moved);
      check_box(got, c.expected, scale, 1e-12);
      CHECK(sieve_size_m(moved) == got.intermediate_m);
      // S is a width the rock has along the reported axis.
      CHECK(std::abs(width_along(moved.vertices(), got.small_axis) - got.small_m) <= 1e-12 * got.large_m);
      // The generator's overload (a mesh, Newell normals), on the shape turned about its centroid as
      // the generator's cells are.
      const ConvexPolyhedron centred = c.shape.transformed(rotation, -rotation * c.shape.centroid());
      check_box(minimal_width_box(centred.vertices(), centred.faces()), c.expected, 1.0, 1e-12);
    }
}

// Generic rocks (no ties): turned at random, the sieve size changes by rounding only, and it is the
// brute-force one.
TEST_CASE("sieve size: generated rocks turned at random keep their sieve size", "[stats][sieve]") {
  generate::GeneratorSettings s;
  s.count = 40;
  s.form = generate::parse_form_spec("mixed:0.3");
  s.seed = 7;
  Rng rng(3);
  for (const generate::GeneratedRock& g : generate::generate_rocks(s)) {
    const SieveBox box = minimal_width_box(g.shape);
    check_box(box, brute_force_box(g.shape), 1.0, 1e-12);
    const ConvexPolyhedron turned = g.shape.transformed(random_rotation(rng).toRotationMatrix(), Vec3::Zero());
    CHECK(rel(sieve_size_m(turned), box.intermediate_m) < 1e-14);
  }
}
