// Overlap of two convex polyhedra (see intersection.h): S ∩ O = S clipped by every plane of O.
#include "ballast/shape/intersection.h"

#include <Eigen/Eigenvalues>
#include <algorithm>

#include "kernel/vertex_clipper.h"

namespace ballast {
namespace {

// True when every vertex lies on or outside the plane: the plane separates the bodies.
inline bool all_outside(const Plane& p, std::span<const Vec3> vertices, double eps) {
  for (const Vec3& v : vertices)
    if (p.n.dot(v) - p.d < -eps) return false;
  return true;
}

inline Vec3 centre_of(const PolyhedronView& p) { return 0.5 * (p.bounds.lo + p.bounds.hi); }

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

  // S is clipped by the planes of O. Plane labels: A's faces 0..na-1, B's na..na+nb-1.
  const bool start_a = a.vertices.size() <= b.vertices.size();
  const PolyhedronView& S = start_a ? a : b;
  const PolyhedronView& O = start_a ? b : a;
  const int s_offset = start_a ? 0 : na, o_offset = start_a ? na : 0;
  const Vec3 u = centre_of(O) - centre_of(S);

  // The faces of S turned most towards O are the likeliest separating planes: try the best two.
  {
    int best0 = -1, best1 = -1;
    double k0 = -2.0, k1 = -2.0;
    for (int i = 0; i < static_cast<int>(S.planes.size()); ++i) {
      const double k = S.planes[i].n.dot(u);
      if (k > k0) { best1 = best0; k1 = k0; best0 = i; k0 = k; }
      else if (k > k1) { best1 = i; k1 = k; }
    }
    for (int i : {best0, best1})
      if (i >= 0 && all_outside(S.planes[i], O.vertices, eps)) {
        out.separating_plane = i + s_offset;
        return false;
      }
  }

  // The plane of O turned most towards S cuts first, visiting only the part of S beyond it; the
  // rest then clip that small piece, and most miss its bounding box.
  int first = 0;
  double first_key = 2.0;
  for (int j = 0; j < static_cast<int>(O.planes.size()); ++j) {
    const double k = O.planes[j].n.dot(u);
    if (k < first_key) { first_key = k; first = j; }
  }
  thread_local detail::VertexClipper clipper;
  auto emptied_by = [&](int j) {
    if (all_outside(O.planes[j], S.vertices, eps)) out.separating_plane = j + o_offset;
    return false;
  };
  if (!clipper.set_clipped_polyhedron(S.vertices, S.face_start, S.face_indices, S.face_neighbours, S.vertex_face_start,
                                      S.vertex_faces, s_offset, S.bounds, O.planes[first].n, O.planes[first].d,
                                      first + o_offset, eps)) {
    // S wholly on or outside the first plane: it separates (the clipper has just checked every vertex).
    out.separating_plane = first + o_offset;
    return false;
  }
  // The rest, deepest into the piece's bounding box first: deep cuts leave less for the others. The
  // depths are taken once; the box shrinks with every cut, so a plane taken later may no longer
  // reach it, which clip() sees from the box alone. A plane that misses the box at the start can
  // never cut and is left out. Branch-free selection: which planes reach is unpredictable.
  thread_local std::vector<int> cand;
  thread_local std::vector<double> depth;
  cand.resize(O.planes.size());
  depth.resize(O.planes.size());
  int n_cand = 0;
  for (int j = 0; j < static_cast<int>(O.planes.size()); ++j) {
    const double reach = clipper.box_reach(O.planes[j].n, O.planes[j].d);
    cand[n_cand] = j;
    depth[n_cand] = reach;
    n_cand += (j != first) & (reach > eps);
  }
  while (n_cand > 0) {
    double best = depth[0];
    int best_at = 0;
    for (int i = 1; i < n_cand; ++i) {
      const bool deeper = depth[i] > best;
      best = deeper ? depth[i] : best;
      best_at = deeper ? i : best_at;
    }
    const int j = cand[best_at];
    --n_cand;
    cand[best_at] = cand[n_cand];
    depth[best_at] = depth[n_cand];
    const Plane& p = O.planes[j];
    if (!clipper.clip(p.n, p.d, j + o_offset, eps)) return emptied_by(j);
  }
  double volume;
  Vec3 centroid;
  clipper.volume_and_centroid(volume, centroid);
  if (!(volume > 0.0)) return false;
  out.volume = volume;
  out.centroid = centroid;

  // Crossing segments: edges of the overlap between a face of A (label < na) and a face of B.
  clipper.crossings(na, out.crossings);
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
  // The closed-form 3x3 solver: several times faster than the iterative one, and accurate here
  // because a plane is only accepted when the smallest spread is well separated (below).
  Eigen::SelfAdjointEigenSolver<Mat3> eig;
  eig.computeDirect(cov);
  const Vec3 ev = eig.eigenvalues();
  // A plane needs two clearly non-zero spreads and a clearly smaller third.
  if (!(ev(1) > 1e-12 * ev(2)) || !(ev(0) < 0.5 * ev(1))) return fallback;
  Vec3 n = eig.eigenvectors().col(0);
  if (n.dot(fallback) < 0) n = -n;
  return n;
}

}  // namespace ballast
