// ConvexPolyhedron::from_halfspaces: clip a box by every plane, twice. The first box is huge (a
// million times the planes' distance from the origin) and tells bounded from unbounded; the second is
// the first result's bounding box, slightly enlarged, so the final vertices carry full precision.
#include <Eigen/Eigenvalues>
#include <cmath>

#include "ballast/shape/convex_polyhedron.h"
#include "kernel/polytope_clipper.h"

namespace ballast {

ConvexPolyhedron ConvexPolyhedron::from_halfspaces(std::span<const Plane> input) {
  if (input.size() < 4) throw GeometryError("a bounded intersection needs at least 4 half-spaces, got " + std::to_string(input.size()));
  std::vector<Plane> planes;
  planes.reserve(input.size());
  double reach = 0.0;
  for (size_t i = 0; i < input.size(); ++i) {
    const Plane& p = input[i];
    if (!p.n.allFinite() || !std::isfinite(p.d))
      throw GeometryError("half-space " + std::to_string(i) + " has a NaN or infinite coefficient");
    const double len = p.n.norm();
    if (!(len > 0.0)) throw GeometryError("half-space " + std::to_string(i) + " has a zero normal");
    planes.push_back({p.n / len, p.d / len});
    reach = std::max(reach, std::abs(p.d / len));
  }
  if (reach == 0.0)
    throw GeometryError("all planes pass through the origin: the intersection is a cone (unbounded) or a point");

  detail::PolytopeClipper clipper;
  const double big = 1e6 * reach;
  clipper.set_box(Vec3::Constant(-big), Vec3::Constant(big));
  for (size_t i = 0; i < planes.size(); ++i)
    if (!clipper.clip(planes[i].n, planes[i].d, static_cast<int>(i), 1e-14 * big))
      throw GeometryError("the half-spaces' intersection is empty or has no volume (at half-space " + std::to_string(i) + ")");
  if (clipper.has_label_in(-6, -1))
    throw GeometryError("the half-spaces' intersection is unbounded (or larger than 1e6 times the planes' distance from the origin)");

  Aabb box;
  for (int f = 0; f < clipper.num_faces(); ++f)
    for (int k = clipper.loop_begin(f); k < clipper.loop_end(f); ++k) box.extend(clipper.positions()[clipper.loop_vertex(k)]);
  const double size = box.diagonal();
  const Vec3 margin = Vec3::Constant(0.01 * size + 1e-12 * big);
  clipper.set_box(box.lo - margin, box.hi + margin);
  for (size_t i = 0; i < planes.size(); ++i)
    if (!clipper.clip(planes[i].n, planes[i].d, static_cast<int>(i), 1e-13 * size))
      throw GeometryError("the half-spaces' intersection has no volume (it vanishes at half-space " + std::to_string(i) + ")");
  if (clipper.has_label_in(-6, -1)) throw GeometryError("internal: the refined intersection touches its bounding box");

  std::vector<Vec3> vertices;
  std::vector<std::vector<int>> faces;
  std::vector<int> labels;
  clipper.extract(vertices, faces, labels);
  // Clipping placed each vertex by interpolation along an edge; put it back exactly on the planes of
  // its faces (least squares when more than three meet) so that faces are planar to rounding.
  std::vector<Mat3> normal_eq(vertices.size(), Mat3::Zero());
  std::vector<Vec3> rhs(vertices.size(), Vec3::Zero());
  std::vector<int> degree(vertices.size(), 0);
  for (size_t f = 0; f < faces.size(); ++f) {
    const Plane& p = planes[labels[f]];
    for (int v : faces[f]) {
      normal_eq[v] += p.n * p.n.transpose();
      rhs[v] += p.d * p.n;
      ++degree[v];
    }
  }
  for (size_t v = 0; v < vertices.size(); ++v) {
    if (degree[v] < 3) continue;
    Eigen::SelfAdjointEigenSolver<Mat3> eig(normal_eq[v]);
    const Vec3 ev = eig.eigenvalues();  // ascending
    if (!(ev(0) > 1e-6 * ev(2))) continue;  // planes nearly parallel: keep the clipped position
    const Vec3 x = eig.eigenvectors() * ((eig.eigenvectors().transpose() * rhs[v]).cwiseQuotient(ev));
    if ((x - vertices[v]).norm() < 1e-9 * size) vertices[v] = x;
  }
  std::vector<Plane> face_planes;
  for (int l : labels) face_planes.push_back(planes[l]);
  return from_clipped(std::move(vertices), std::move(faces), std::move(face_planes));
}

std::pair<std::optional<ConvexPolyhedron>, std::optional<ConvexPolyhedron>> ConvexPolyhedron::cut(const Plane& plane) const {
  if (!plane.n.allFinite() || !std::isfinite(plane.d) || !(plane.n.norm() > 0.0))
    throw GeometryError("cutting plane has a NaN, infinite or zero coefficient");
  const double len = plane.n.norm();
  const Vec3 n = plane.n / len;
  const double d = plane.d / len;
  const double eps = 1e-13 * length_scale();
  auto part = [&](const Vec3& pn, double pd) -> std::optional<ConvexPolyhedron> {
    detail::PolytopeClipper clipper;
    clipper.set_polyhedron(*this);
    if (!clipper.clip(pn, pd, -100, eps)) return std::nullopt;
    double volume;
    Vec3 centroid;
    clipper.volume_and_centroid(volume, centroid);
    if (volume <= 1e-12 * mass_.volume) return std::nullopt;  // a sliver within the tolerance band
    std::vector<Vec3> vertices;
    std::vector<std::vector<int>> faces;
    std::vector<int> labels;
    clipper.extract(vertices, faces, labels);
    std::vector<Plane> planes;
    for (int l : labels) planes.push_back(l >= 0 ? planes_[l] : Plane{pn, pd});
    return from_clipped(std::move(vertices), std::move(faces), std::move(planes));
  };
  return {part(n, d), part(-n, -d)};
}

}  // namespace ballast
