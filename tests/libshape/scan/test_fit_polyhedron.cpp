// The steps of fit_polyhedron on cases with known answers: exact scans of a box and of other known
// solids (no noise, no triangle across an edge), where the planes and faces must come back exactly, and
// hand-made plane sets (a box with a chamfered corner, a redundant plane, a missing side).
#include <catch2/catch.hpp>

#include "ballast/shape/scan/fit_polyhedron.h"
#include "convert_support.h"

using namespace ballast;

namespace {

const Vec3 kHalf(0.03, 0.02, 0.015);
const Vec3 kCentre(0.1, -0.2, 0.05);

std::vector<scan::FittedPlane> fitted(const std::vector<Plane>& planes) {
  std::vector<scan::FittedPlane> out;
  for (const Plane& p : planes) {
    scan::FittedPlane fp;
    fp.plane = p;
    out.push_back(fp);
  }
  return out;
}

// The plane of p whose normal is closest to n.
const Plane& nearest_plane(const ConvexPolyhedron& p, const Vec3& n) {
  int best = 0;
  for (int f = 1; f < p.num_faces(); ++f)
    if (p.planes()[f].n.dot(n) > p.planes()[best].n.dot(n)) best = f;
  return p.planes()[best];
}

// Every plane equals one of truth's planes, each of truth's planes is matched once.
void check_planes_exact(const std::vector<scan::FittedPlane>& planes, const ConvexPolyhedron& truth, double tol) {
  REQUIRE(static_cast<int>(planes.size()) == truth.num_faces());
  for (const auto& fp : planes) {
    const Plane& t = nearest_plane(truth, fp.plane.n);
    CHECK((fp.plane.n - t.n).norm() < tol);
    CHECK(std::abs(fp.plane.d - t.d) < tol * truth.r_eq());
  }
  for (int f = 0; f < truth.num_faces(); ++f) {
    int hits = 0;
    for (const auto& fp : planes) hits += fp.plane.n.dot(truth.planes()[f].n) > 1 - 1e-6 ? 1 : 0;
    CHECK(hits == 1);
  }
}

// The box of kHalf around kCentre, its exact scan (n x n triangles per face half) and segmentation.
struct BoxScan {
  ConvexPolyhedron box;
  scan::TriangleMesh mesh;
  scan::Segmentation seg;
  explicit BoxScan(int n)
      : box(test::box(kHalf, kCentre)), mesh(test::exact_scan(box, n)), seg(test::segment(mesh, box.r_eq())) {}
};

double keep_distance(const scan::Segmentation& seg, const scan::FitParams& params) {
  return std::max(params.trim_sigmas * seg.noise, 0.5 * seg.distance);  // as fit_polyhedron sets it
}

// A plane cutting the box's (+,+,+) corner so that the cut-off tetrahedron has legs `leg` along x, y, z.
Plane corner_cut(double leg) {
  const Vec3 corner = kCentre + kHalf;
  const Vec3 n = Vec3::Ones().normalized();
  return {n, n.dot(corner) - leg / std::sqrt(3.0)};
}

ConvexPolyhedron prism(int sides, double radius, double half_height) {
  std::vector<Vec3> v;
  for (int k = 0; k < sides; ++k)
    for (double z : {-half_height, half_height})
      v.emplace_back(radius * std::cos(2 * M_PI * k / sides + 0.3), radius * std::sin(2 * M_PI * k / sides + 0.3), z);
  return ConvexPolyhedron::from_points(v);
}

}  // namespace

TEST_CASE("farthest_in_front and explaining_plane: the one assignment rule", "[convert][scan]") {
  const ConvexPolyhedron cube = test::box(Vec3::Ones());
  const auto& planes = cube.planes();
  // (0.5, 0.2, -0.9) is 0.1 inside the z = -1 face, farther inside every other one.
  const Vec3 x(0.5, 0.2, -0.9);
  const scan::PlaneChoice c = scan::farthest_in_front(planes, x);
  REQUIRE(c.plane >= 0);
  CHECK(planes[c.plane].n.z() == Approx(-1));
  CHECK(c.signed_distance == Approx(-0.1));
  // Without that face, the x = 1 face (0.5 inside) is next.
  std::vector<char> skip(planes.size(), 0);
  skip[c.plane] = 1;
  const scan::PlaneChoice next = scan::farthest_in_front(planes, x, &skip);
  CHECK(planes[next.plane].n.x() == Approx(1));
  CHECK(next.signed_distance == Approx(-0.5));
  std::fill(skip.begin(), skip.end(), 1);
  CHECK(scan::farthest_in_front(planes, x, &skip).plane == -1);
  // Explained: near enough and facing the same way.
  const Vec3 down(0, 0, -1);
  CHECK(scan::explaining_plane(planes, x, down, 0.2, 0.9) == c.plane);
  CHECK(scan::explaining_plane(planes, x, down, 0.05, 0.9) == -1);               // too far
  CHECK(scan::explaining_plane(planes, x, Vec3(0.6, 0, -0.8), 0.2, 0.9) == -1);  // cos 0.8 < 0.9
  CHECK(scan::explaining_plane(planes, x, Vec3(0.6, 0, -0.8), 0.2, 0.8) == c.plane);
}

TEST_CASE("scan_support_planes: the box's support function in 26 directions", "[convert][scan]") {
  // The principal frame of a box's vertices is the box's own (distinct extents), and the support of an
  // axis-aligned box in direction n is n.centre + sum_i |n_i| half_i.
  const ConvexPolyhedron box = test::box(kHalf, kCentre);
  const scan::TriangleMesh mesh = test::exact_scan(box, 6);
  const std::vector<scan::FittedPlane> support = scan::scan_support_planes(mesh);
  REQUIRE(support.size() == 26);
  int axes[4] = {0, 0, 0, 0};
  for (const auto& s : support) {
    CHECK(s.support);
    const Vec3& n = s.plane.n;
    CHECK(s.plane.d == Approx(n.dot(kCentre) + n.cwiseAbs().dot(kHalf)).epsilon(1e-12));
    int nonzero = 0;
    for (int i = 0; i < 3; ++i) nonzero += std::abs(n(i)) > 1e-9 ? 1 : 0;
    ++axes[nonzero];
  }
  CHECK(axes[1] == 6);   // faces of the cube of directions
  CHECK(axes[2] == 12);  // edges
  CHECK(axes[3] == 8);   // corners
}

TEST_CASE("intersect_planes and close_with_support_planes", "[convert][scan]") {
  const ConvexPolyhedron box = test::box(kHalf, kCentre);
  const double volume = 8 * kHalf.prod();
  std::vector<scan::FittedPlane> planes = fitted(box.planes());
  const auto closed = scan::intersect_planes(planes);
  REQUIRE(closed);
  CHECK(closed->volume() == Approx(volume).epsilon(1e-12));
  CHECK(!scan::intersect_planes({planes.begin(), planes.begin() + 3}));  // fewer than 4
  // Without its +z side the box is open; the support planes close it where the scan ends, which for
  // the scan of the box itself is the missing face.
  std::vector<scan::FittedPlane> open;
  for (const auto& p : planes)
    if (p.plane.n.z() < 0.5) open.push_back(p);
  REQUIRE(open.size() == 5);
  CHECK(!scan::intersect_planes(open));
  const scan::TriangleMesh mesh = test::exact_scan(box, 6);
  bool support_added = true;  // already spent: no second try
  std::vector<scan::FittedPlane> again = open;
  CHECK(!scan::close_with_support_planes(mesh, again, support_added));
  CHECK(again.size() == 5);
  support_added = false;
  const auto with_support = scan::close_with_support_planes(mesh, open, support_added);
  REQUIRE(with_support);
  CHECK(support_added);
  CHECK(open.size() == 5 + 26);
  CHECK(with_support->volume() == Approx(volume).epsilon(1e-9));
}

TEST_CASE("keep_face_making_planes: redundant planes go, the rest follow the face order", "[convert][scan]") {
  const ConvexPolyhedron box = test::box(kHalf, kCentre);
  std::vector<scan::FittedPlane> planes = fitted(box.planes());
  planes.insert(planes.begin() + 2, fitted({{Vec3::UnitX(), kCentre.x() + 2 * kHalf.x()}})[0]);  // outside the box
  planes.push_back(planes[0]);                                                                   // twice
  const auto poly = scan::intersect_planes(planes);
  REQUIRE(poly);
  scan::keep_face_making_planes(*poly, planes);
  REQUIRE(static_cast<int>(planes.size()) == poly->num_faces());
  REQUIRE(planes.size() == 6);
  for (int f = 0; f < 6; ++f) {
    CHECK((planes[f].plane.n - poly->planes()[f].n).norm() < 1e-12);
    CHECK(planes[f].plane.d == Approx(poly->planes()[f].d).epsilon(1e-12));
  }
}

TEST_CASE("fit_region_planes: exact planes back, a face split by a hole merged", "[convert][scan]") {
  const ConvexPolyhedron box = test::box(kHalf, kCentre);
  scan::TriangleMesh mesh = test::exact_scan(box, 40);
  const scan::FitParams params;
  {
    const scan::Segmentation seg = test::segment(mesh, box.r_eq());
    int merged = -1;
    const auto planes = scan::fit_region_planes(mesh, seg, params, keep_distance(seg, params), merged);
    CHECK(merged == 0);
    check_planes_exact(planes, box, 1e-9);
  }
  // A band 8 mm wide (several surfel cells) cut across the top face: the growing finds its two halves
  // as two regions, which are one plane.
  std::vector<scan::Triangle> kept;
  for (size_t t = 0; t < mesh.triangles.size(); ++t) {
    const Vec3 c = mesh.triangle_centroid(static_cast<int>(t));
    if (c.z() > kCentre.z() + kHalf.z() - 1e-9 && std::abs(c.x() - kCentre.x()) < 0.004) continue;
    kept.push_back(mesh.triangles[t]);
  }
  mesh.triangles = kept;
  const scan::Segmentation seg = test::segment(mesh, box.r_eq());
  REQUIRE(seg.regions.size() == 7);
  int merged = -1;
  const auto planes = scan::fit_region_planes(mesh, seg, params, keep_distance(seg, params), merged);
  CHECK(merged == 1);
  check_planes_exact(planes, box, 1e-9);
}

TEST_CASE("refine_planes_over_cells: a missing face comes back from the unexplained cells", "[convert][scan]") {
  const BoxScan b(40);
  const scan::FitParams params;
  int merged = 0;
  std::vector<scan::FittedPlane> planes =
      scan::fit_region_planes(b.mesh, b.seg, params, keep_distance(b.seg, params), merged);
  REQUIRE(planes.size() == 6);
  planes.erase(planes.begin() + 2);
  scan::refine_planes_over_cells(b.seg, params, keep_distance(b.seg, params), planes);
  check_planes_exact(planes, b.box, 1e-9);
}

TEST_CASE("drop_unsupported_faces: a chamfer the scan does not have goes", "[convert][scan]") {
  const BoxScan b(40);
  const scan::FitParams params;
  // Two chamfers: one narrower than a surfel cell, one 8 mm wide with no scan on it.
  for (double leg : {0.5 * b.seg.cell, 0.008}) {
    std::vector<scan::FittedPlane> planes = fitted(b.box.planes());
    planes.push_back(fitted({corner_cut(leg)})[0]);
    auto poly = scan::intersect_planes(planes);
    REQUIRE(poly);
    REQUIRE(poly->num_faces() == 7);
    scan::keep_face_making_planes(*poly, planes);
    CHECK(scan::drop_unsupported_faces(b.seg, keep_distance(b.seg, params), *poly, planes) == 1);
    CHECK(poly->num_faces() == 6);
    CHECK(poly->volume() == Approx(b.box.volume()).epsilon(1e-12));
    check_planes_exact(planes, b.box, 1e-12);
  }
}

TEST_CASE("drop_small_and_extra_faces: under min_face_fraction, then down to max_faces", "[convert][scan]") {
  const ConvexPolyhedron box = test::box(kHalf, kCentre);
  const scan::TriangleMesh mesh = test::exact_scan(box, 6);
  // A corner cut with legs a makes an equilateral triangle of side a sqrt(2): area a^2 sqrt(3) / 2.
  // The box's surface is 0.0108 m^2, so a 3 mm cut is 0.072 % of it and a 10 mm cut 0.8 %.
  std::vector<Plane> cuts = {corner_cut(0.003)};
  for (const Vec3& s : {Vec3(-1, 1, 1), Vec3(1, -1, 1)}) {  // two more corners, 10 and 12 mm cuts
    const Vec3 n = s.normalized();
    const Vec3 c = kCentre + s.cwiseProduct(kHalf);
    cuts.push_back({n, n.dot(c) - (s.x() < 0 ? 0.010 : 0.012) / std::sqrt(3.0)});
  }
  std::vector<scan::FittedPlane> all = fitted(box.planes());
  for (const Plane& c : cuts) all.push_back(fitted({c})[0]);
  {
    std::vector<scan::FittedPlane> planes = all;
    auto poly = scan::intersect_planes(planes);
    REQUIRE(poly);
    REQUIRE(poly->num_faces() == 9);
    scan::keep_face_making_planes(*poly, planes);
    scan::FitParams params;  // min_face_fraction 0.005, max_faces 40
    scan::FitResult result;
    bool support_added = false;
    scan::drop_small_and_extra_faces(mesh, params, support_added, *poly, planes, result);
    CHECK(result.dropped_small == 1);  // the 3 mm cut (0.07 %); the others are 0.8 % and 1.2 %
    CHECK(result.dropped_for_max == 0);
    CHECK(poly->num_faces() == 8);
    CHECK(!support_added);
  }
  {
    std::vector<scan::FittedPlane> planes = all;
    auto poly = scan::intersect_planes(planes);
    scan::keep_face_making_planes(*poly, planes);
    scan::FitParams params;
    params.min_face_fraction = 0;
    params.max_faces = 7;
    scan::FitResult result;
    bool support_added = false;
    scan::drop_small_and_extra_faces(mesh, params, support_added, *poly, planes, result);
    CHECK(result.dropped_small == 0);
    CHECK(result.dropped_for_max == 2);  // the two smallest cuts
    REQUIRE(poly->num_faces() == 7);
    int cut_faces = 0;
    for (const auto& p : planes)
      if (std::abs(p.plane.n.x()) > 0.1 && std::abs(p.plane.n.y()) > 0.1) {
        ++cut_faces;
        CHECK(p.plane.n.x() > 0);  // the 12 mm cut, at (+, -, +)
        CHECK(p.plane.n.y() < 0);
      }
    CHECK(cut_faces == 1);
  }
}

TEST_CASE("fit_polyhedron: known solids' exact scans give their planes and faces back", "[convert][scan]") {
  std::vector<std::pair<std::string, ConvexPolyhedron>> solids;
  solids.emplace_back("box", test::box(kHalf, kCentre));
  solids.emplace_back("octahedron",
                      ConvexPolyhedron::from_points(std::vector<Vec3>{
                          {0.03, 0, 0}, {-0.03, 0, 0}, {0, 0.03, 0}, {0, -0.03, 0}, {0, 0, 0.03}, {0, 0, -0.03}}));
  solids.emplace_back("tetrahedron",
                      ConvexPolyhedron::from_points(std::vector<Vec3>{
                          {0.03, 0.03, 0.03}, {-0.03, -0.03, 0.03}, {-0.03, 0.03, -0.03}, {0.03, -0.03, -0.03}}));
  solids.emplace_back("triangular prism", prism(3, 0.03, 0.02));
  solids.emplace_back("hexagonal prism", prism(6, 0.03, 0.02));
  for (const auto& [name, truth] : solids) {
    INFO(name);
    const scan::TriangleMesh mesh = test::exact_scan(truth, 30);
    const scan::Segmentation seg = test::segment(mesh, truth.r_eq());
    const scan::FitParams params;
    // The regions' robust planes are the faces' planes (edge samples trimmed).
    int merged = 0;
    check_planes_exact(scan::fit_region_planes(mesh, seg, params, keep_distance(seg, params), merged), truth, 1e-9);
    // The whole fit has the true faces. Its refinement refits the planes to whole surfel cells, and a
    // cell across an edge that the assignment keeps tilts its face's plane slightly: the volume is
    // exact for the box and within 0.1 % for the others.
    const scan::FitResult fit = scan::fit_polyhedron(mesh, seg, params);
    CHECK(fit.polyhedron.num_faces() == truth.num_faces());
    CHECK(fit.support_planes == 0);
    CHECK(fit.polyhedron.volume() == Approx(truth.volume()).epsilon(name == "box" ? 1e-9 : 1e-3));
    CHECK(scan::explained_fraction(seg, fit.polyhedron) > 0.8);
  }
}

TEST_CASE("explained_fraction: a face moved off the scan is not explained", "[convert][scan]") {
  const ConvexPolyhedron box = test::box(kHalf, kCentre);
  const scan::TriangleMesh mesh = test::exact_scan(box, 40);
  const scan::Segmentation seg = test::segment(mesh, box.r_eq());
  const double whole = scan::explained_fraction(seg, box);
  CHECK(whole > 0.9);  // all but the cells across the edges
  // The +x face pushed out by twice the segmentation's distance: its cells (40 mm x 30 mm of the 108 cm^2
  // surface, 11.1 %) are no longer within reach of their face.
  std::vector<Plane> planes = box.planes();
  for (Plane& p : planes)
    if (p.n.x() > 0.5) p.d += 2 * seg.distance;
  const ConvexPolyhedron moved = ConvexPolyhedron::from_halfspaces(planes);
  const double share = 4 * kHalf.y() * kHalf.z() / box.surface_area();
  CHECK(share == Approx(0.0012 / 0.0108));
  CHECK(scan::explained_fraction(seg, moved) == Approx(whole - share).margin(0.02));
}
