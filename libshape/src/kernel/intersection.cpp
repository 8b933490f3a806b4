// Overlap of two convex polyhedra (see intersection.h). Why skipping planes is exact: a plane whose
// half-space strictly contains the clipping box, or the whole other body, cannot touch A ∩ B; and if
// a set of such planes is dropped from both bodies at once, the first point of A' ∩ B' outside a
// dropped plane would lie in A ∩ B on that plane, which strict containment rules out.
#include "ballast/shape/intersection.h"

#include <Eigen/Eigenvalues>

#include "kernel/polytope_clipper.h"

namespace ballast {
namespace {

// Largest value of n·x over the box: the corner the normal points to.
inline double box_support(const Vec3& n, const Vec3& lo, const Vec3& hi) {
  return (n.x() > 0 ? n.x() * hi.x() : n.x() * lo.x()) + (n.y() > 0 ? n.y() * hi.y() : n.y() * lo.y()) +
         (n.z() > 0 ? n.z() * hi.z() : n.z() * lo.z());
}

// True when every vertex lies on or outside the plane: the plane separates the bodies.
inline bool all_outside(const Plane& p, std::span<const Vec3> vertices, double eps) {
  for (const Vec3& v : vertices)
    if (p.n.dot(v) - p.d < -eps) return false;
  return true;
}

const Plane& plane_of(const PolyhedronView& a, const PolyhedronView& b, int index) {
  const int na = static_cast<int>(a.planes.size());
  return index < na ? a.planes[index] : b.planes[index - na];
}

}  // namespace

bool intersect(const PolyhedronView& a, const PolyhedronView& b, Overlap& out, const IntersectionHint& hint) {
  out.volume = 0.0;
  out.crossings.clear();
  out.separating_plane = -1;
  if (!a.bounds.overlaps(b.bounds)) return false;
  const int na = static_cast<int>(a.planes.size()), nb = static_cast<int>(b.planes.size());
  const double scale = std::max(a.bounds.diagonal(), b.bounds.diagonal());
  const double eps = 1e-12 * scale;

  if (hint.separating_plane >= 0 && hint.separating_plane < na + nb) {
    const bool of_a = hint.separating_plane < na;
    if (all_outside(plane_of(a, b, hint.separating_plane), of_a ? b.vertices : a.vertices, eps)) {
      out.separating_plane = hint.separating_plane;
      return false;
    }
  }

  const double margin = 1e-6 * scale;
  const Vec3 lo = a.bounds.lo.cwiseMax(b.bounds.lo) - Vec3::Constant(margin);
  const Vec3 hi = a.bounds.hi.cwiseMin(b.bounds.hi) + Vec3::Constant(margin);
  thread_local detail::PolytopeClipper clipper;
  clipper.set_box(lo, hi);

  for (int i = 0; i < na + nb; ++i) {
    const Plane& p = plane_of(a, b, i);
    if (box_support(p.n, lo, hi) - p.d < -eps) continue;  // the whole box is inside this plane
    if (!clipper.clip(p.n, p.d, i, eps)) {
      if (all_outside(p, i < na ? b.vertices : a.vertices, eps)) out.separating_plane = i;
      return false;
    }
  }
  double volume;
  Vec3 centroid;
  clipper.volume_and_centroid(volume, centroid);
  if (!(volume > 0.0)) return false;
  out.volume = volume;
  out.centroid = centroid;

  // Crossing segments: edges of the overlap between a face of A (label < na) and a face of B.
  const auto& pos = clipper.positions();
  for (int f = 0; f < clipper.num_faces(); ++f) {
    const int label = clipper.face_label(f);
    if (label < 0 || label >= na) continue;
    const int begin = clipper.loop_begin(f), end = clipper.loop_end(f);
    for (int k = begin; k < end; ++k) {
      const int nbr = clipper.loop_neighbour(k);
      if (nbr >= na && nbr < na + nb)
        out.crossings.push_back({pos[clipper.loop_vertex(k)], pos[clipper.loop_vertex(k + 1 < end ? k + 1 : begin)]});
    }
  }
  return true;
}

std::optional<ConvexPolyhedron> intersection_polyhedron(const ConvexPolyhedron& a, const ConvexPolyhedron& b) {
  Overlap o;
  if (!intersect(PolyhedronView::of(a), PolyhedronView::of(b), o)) return std::nullopt;
  std::vector<Plane> planes(b.planes().begin(), b.planes().end());
  planes.insert(planes.end(), a.planes().begin(), a.planes().end());
  // Rebuild from the planes of both: exact, and returns a validated polyhedron.
  try {
    return ConvexPolyhedron::from_halfspaces(planes);
  } catch (const GeometryError&) {
    return std::nullopt;  // the overlap is thinner than the tolerance
  }
}

Vec3 fit_contact_normal(const std::vector<CrossingSegment>& segments, const Vec3& towards) {
  const double tn = towards.norm();
  const Vec3 fallback = tn > 0 ? Vec3(towards / tn) : Vec3::UnitZ();
  double total = 0.0;
  Vec3 first = Vec3::Zero();
  for (const auto& s : segments) {
    const double l = (s.b - s.a).norm();
    total += l;
    first += l * 0.5 * (s.a + s.b);
  }
  if (!(total > 0.0)) return fallback;
  const Vec3 c = first / total;
  // Integral along each segment of (x - c)(x - c)^T: exact for straight segments.
  Mat3 cov = Mat3::Zero();
  for (const auto& s : segments) {
    const double l = (s.b - s.a).norm();
    const Vec3 p = s.a - c, q = s.b - c;
    cov += l * ((p * p.transpose() + q * q.transpose()) / 3.0 + (p * q.transpose() + q * p.transpose()) / 6.0);
  }
  Eigen::SelfAdjointEigenSolver<Mat3> eig(cov);
  const Vec3 ev = eig.eigenvalues();
  // A plane needs two clearly non-zero spreads and a clearly smaller third.
  if (!(ev(1) > 1e-12 * ev(2)) || !(ev(0) < 0.5 * ev(1))) return fallback;
  Vec3 n = eig.eigenvectors().col(0);
  if (n.dot(fallback) < 0) n = -n;
  return n;
}

}  // namespace ballast
