// Overlap of two convex polyhedra: the hot kernel of the DEM contact law.
//
// The overlap A ∩ B is built by clipping the body with fewer vertices by the face planes of the other,
// those facing it first: for a small overlap the first cut already leaves a small piece, and most
// later planes leave it untouched (a cheap test of its few vertices). The result gives the overlap
// volume and centroid, and the segments where the two surfaces cross (the edges of the overlap that
// separate a face of A from a face of B), to which the contact normal is fitted.
#pragma once
#include <vector>

#include "ballast/shape/convex_polyhedron.h"

namespace ballast {

// A read-only view of a convex polyhedron placed in the common frame: vertices, outward face planes
// and bounding box (which move with the body), and the face loops with their neighbours (which do
// not). The DEM keeps the moving parts per body per step, so no polyhedron is copied.
struct PolyhedronView {
  std::span<const Vec3> vertices;
  std::span<const Plane> planes;
  Aabb bounds;
  std::span<const int> face_start, face_indices, face_neighbours;
  std::span<const int> vertex_face_start, vertex_faces;
  static PolyhedronView of(const ConvexPolyhedron& p) {
    return {p.vertices(),     p.planes(),          p.bounds(),         p.face_start(),
            p.face_indices(), p.face_neighbours(), p.vertex_face_start(), p.vertex_faces()};
  }
};

struct CrossingSegment {
  Vec3 a, b;
};

struct Overlap {
  double volume = 0.0;           // m^3, 0 when the bodies only touch or are apart
  Vec3 centroid = Vec3::Zero();  // m
  std::vector<CrossingSegment> crossings;  // surface-crossing segments, oriented arbitrarily
  // Index of a face plane (of A if < nA, else of B at index - nA) that separates the two bodies, or -1.
  // Feed it back through IntersectionHint to reject the same pair cheaply on the next step.
  int separating_plane = -1;
  bool overlapping() const { return volume > 0.0; }
};

// Temporal coherence: what the previous step learnt about this pair.
struct IntersectionHint {
  int separating_plane = -1;
};

// Computes A ∩ B. Returns true when the volume is positive. `scale` defaults to the two bodies'
// size; the classification tolerance is 1e-12 of it. Thread-safe (per-thread scratch space).
bool intersect(const PolyhedronView& a, const PolyhedronView& b, Overlap& out,
               const IntersectionHint& hint = {});

// Convenience for whole polyhedra; also returns the overlap as a polyhedron when it has volume.
std::optional<ConvexPolyhedron> intersection_polyhedron(const ConvexPolyhedron& a, const ConvexPolyhedron& b);

// Least-squares plane through the crossing segments (weighted by length, integrated along each
// segment); returns its unit normal oriented along `towards` (typically centroid_B - centroid_A).
// Falls back to `towards` normalised when the segments do not define a plane.
Vec3 fit_contact_normal(const std::vector<CrossingSegment>& segments, const Vec3& towards);

}  // namespace ballast
