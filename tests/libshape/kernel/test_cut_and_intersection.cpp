// Cutting by a plane and the overlap of two polyhedra: exactness, symmetry, degenerate contacts.
#include <catch2/catch.hpp>

#include "ballast/shape/intersection.h"
#include "shape_fixtures.h"

using namespace ballast;
using namespace ballast::test;

namespace {
// Second moment about the origin (unit density): what two parts of a cut must add up to.
Mat3 second_moment_about_origin(const ConvexPolyhedron& p) {
  const Mat3 C = 0.5 * p.mass().inertia.trace() * Mat3::Identity() - p.mass().inertia;  // about centroid
  return C + p.volume() * p.centroid() * p.centroid().transpose();
}
}  // namespace

TEST_CASE("a cut's two parts add up to the original", "[kernel][cut]") {
  Rng rng(11);
  int both = 0;
  for (const auto& p : random_family(rng, 300)) {
    const Vec3 n = random_unit_vector(rng);
    const Vec3 through = p.centroid() + 0.3 * p.r_eq() * (uniform01_vec3(rng) - Vec3::Constant(0.5));
    auto [below, above] = p.cut({n, n.dot(through)});
    REQUIRE((below || above));
    if (!below || !above) continue;
    ++both;
    CHECK(rel(below->volume() + above->volume(), p.volume()) < 1e-12);
    const Vec3 c = (below->volume() * below->centroid() + above->volume() * above->centroid()) / p.volume();
    CHECK((c - p.centroid()).norm() < 1e-11 * p.length_scale());
    const Mat3 M = second_moment_about_origin(*below) + second_moment_about_origin(*above);
    CHECK((M - second_moment_about_origin(p)).norm() < 1e-10 * second_moment_about_origin(p).norm());
    for (const Vec3& v : below->vertices()) CHECK(n.dot(v) - n.dot(through) <= 1e-12 * p.length_scale());
    for (const Vec3& v : above->vertices()) CHECK(n.dot(v) - n.dot(through) >= -1e-12 * p.length_scale());
    CHECK(below->num_vertices() - below->num_edges() + below->num_faces() == 2);
  }
  CHECK(both > 250);
}

TEST_CASE("cutting through vertices and along faces", "[kernel][cut]") {
  auto c = cube(1.0);
  auto [lo, hi] = c.cut({Vec3(1, 1, 0).normalized(), std::sqrt(0.5)});  // through the diagonal edges
  REQUIRE(lo);
  REQUIRE(hi);
  CHECK(rel(lo->volume(), 0.5) < 1e-14);
  CHECK(lo->num_faces() == 5);
  CHECK(lo->num_vertices() == 6);
  auto [none, all] = c.cut({Vec3::UnitZ(), 0.0});  // along the bottom face
  CHECK(!none);
  REQUIRE(all);
  CHECK(rel(all->volume(), 1.0) < 1e-15);
  CHECK(all->num_faces() == 6);
}

TEST_CASE("two cubes face to face: volume, centroid, normal from crossings", "[kernel][intersection]") {
  const double a = 0.03, b = 0.02, h = 0.002;  // a smaller cube B sunk by h into the top of A
  auto A = cube(a);
  auto B = cube(b, Vec3(0.006, 0.004, a - h));
  Overlap o;
  REQUIRE(intersect(PolyhedronView::of(A), PolyhedronView::of(B), o));
  CHECK(rel(o.volume, b * b * h) < 1e-12);
  CHECK((o.centroid - Vec3(0.006 + b / 2, 0.004 + b / 2, a - h / 2)).norm() < 1e-14);
  // The surfaces cross along the square where B's sides pierce A's top face.
  double length = 0.0;
  for (const auto& s : o.crossings) {
    CHECK(std::abs(s.a.z() - a) < 1e-15);
    CHECK(std::abs(s.b.z() - a) < 1e-15);
    length += (s.b - s.a).norm();
  }
  CHECK(rel(length, 4 * b) < 1e-12);
  const Vec3 n = fit_contact_normal(o.crossings, B.centroid() - A.centroid());
  CHECK((n - Vec3::UnitZ()).norm() < 1e-12);

  // Equal cubes stacked exactly: the side faces coincide, the normal is still the face normal.
  auto C = cube(a, Vec3(0, 0, a - h));
  REQUIRE(intersect(PolyhedronView::of(A), PolyhedronView::of(C), o));
  CHECK(rel(o.volume, a * a * h) < 1e-12);
  CHECK((fit_contact_normal(o.crossings, C.centroid() - A.centroid()) - Vec3::UnitZ()).norm() < 1e-12);
  // and oriented from A to B
  REQUIRE(intersect(PolyhedronView::of(C), PolyhedronView::of(A), o));
  CHECK((fit_contact_normal(o.crossings, A.centroid() - C.centroid()) + Vec3::UnitZ()).norm() < 1e-12);
}

TEST_CASE("touching without overlap gives zero, finite results", "[kernel][intersection]") {
  auto A = cube(1.0);
  Overlap o;
  for (const Vec3& at : {Vec3(1, 0, 0), Vec3(1, 1, 0), Vec3(1, 1, 1), Vec3(0.5, 0.3, 1.0), Vec3(1.0, 0.5, 0.0)}) {
    auto B = cube(1.0, at);
    CHECK(!intersect(PolyhedronView::of(A), PolyhedronView::of(B), o));
    CHECK(o.volume == 0.0);
    CHECK(std::isfinite(o.centroid.norm()));
  }
  // identical cubes: every face coplanar with one of the other
  CHECK(intersect(PolyhedronView::of(A), PolyhedronView::of(A), o));
  CHECK(rel(o.volume, 1.0) < 1e-14);
  CHECK((o.centroid - Vec3::Constant(0.5)).norm() < 1e-14);
  // the same cube shifted along one face: sides coplanar
  auto B = cube(1.0, Vec3(0.25, 0, 0));
  CHECK(intersect(PolyhedronView::of(A), PolyhedronView::of(B), o));
  CHECK(rel(o.volume, 0.75) < 1e-14);
  // a vertex poking into a face: an octahedron's apex sunk by d into A's top, overlap a square pyramid
  const double d = 0.01, edge = 0.5, apex = edge / std::sqrt(2.0);
  auto O = octahedron(edge).translated(Vec3(0.5, 0.5, 1.0 - d + apex));
  REQUIRE(intersect(PolyhedronView::of(A), PolyhedronView::of(O), o));
  CHECK(rel(o.volume, 2.0 * d * d * d / 3.0) < 1e-9);
  CHECK((o.centroid - Vec3(0.5, 0.5, 1.0 - d / 4)).norm() < 1e-9 * d);
  CHECK((fit_contact_normal(o.crossings, O.centroid() - A.centroid()) - Vec3::UnitZ()).norm() < 1e-9);
}

TEST_CASE("intersection is symmetric, inside both parents, and matches Monte Carlo", "[kernel][intersection]") {
  Rng rng(99);
  auto family = random_family(rng, 120);
  int overlapping = 0;
  for (size_t i = 0; i + 1 < family.size(); i += 2) {
    const auto& A = family[i];
    // Place B so the two overlap partially.
    const Vec3 dir = random_unit_vector(rng);
    const double dist = (A.r_eq() + family[i + 1].r_eq()) * (0.3 + 0.7 * uniform01(rng));
    auto B = family[i + 1].translated(A.centroid() - family[i + 1].centroid() + dist * dir);
    Overlap ab, ba;
    const bool hit = intersect(PolyhedronView::of(A), PolyhedronView::of(B), ab);
    CHECK(hit == intersect(PolyhedronView::of(B), PolyhedronView::of(A), ba));
    if (!hit) continue;
    ++overlapping;
    CHECK(rel(ab.volume, ba.volume) < 1e-11);
    CHECK((ab.centroid - ba.centroid).norm() < 1e-11 * A.length_scale());
    CHECK(A.contains(ab.centroid));
    CHECK(B.contains(ab.centroid));
    auto P = intersection_polyhedron(A, B);
    if (P) {
      CHECK(rel(P->volume(), ab.volume) < 1e-9);
      for (const Vec3& v : P->vertices()) {
        CHECK(A.contains(v));
        CHECK(B.contains(v));
      }
    }
    // Monte Carlo over the smaller bounding box of the two.
    const Aabb& box = A.length_scale() < B.length_scale() ? A.bounds() : B.bounds();
    const int N = 20000;
    int inside = 0;
    for (int k = 0; k < N; ++k) {
      const Vec3 x = box.lo + box.size().cwiseProduct(uniform01_vec3(rng));
      inside += A.max_plane_distance(x) <= 0 && B.max_plane_distance(x) <= 0;
    }
    const double boxv = box.size().prod();
    const double f = static_cast<double>(inside) / N;
    const double sigma = boxv * std::sqrt(std::max(f * (1 - f), 1.0 / N) / N);
    CHECK(std::abs(boxv * f - ab.volume) < 4.5 * sigma);
  }
  CHECK(overlapping > 30);
}

TEST_CASE("separating plane hint rejects a pair again", "[kernel][intersection]") {
  auto A = cube(1.0);
  // B turned 45 degrees about z: the bounding boxes overlap, the cubes do not (x + y = 2.19 separates).
  const Mat3 R = Eigen::AngleAxisd(M_PI / 4, Vec3::UnitZ()).toRotationMatrix();
  auto B0 = cube(1.0);
  auto B = B0.transformed(R, Vec3(1.4, 1.5, 0.2) - R * B0.centroid());
  REQUIRE(A.bounds().overlaps(B.bounds()));
  Overlap o;
  CHECK(!intersect(PolyhedronView::of(A), PolyhedronView::of(B), o));
  REQUIRE(o.separating_plane >= 0);
  Overlap again;
  CHECK(!intersect(PolyhedronView::of(A), PolyhedronView::of(B), again, {o.separating_plane}));
  CHECK(again.separating_plane == o.separating_plane);
  // a stale hint on an overlapping pair is ignored
  auto C = cube(1.0, Vec3(0.9, 0, 0));
  CHECK(intersect(PolyhedronView::of(A), PolyhedronView::of(C), again, {o.separating_plane}));
  CHECK(rel(again.volume, 0.1) < 1e-12);
}
