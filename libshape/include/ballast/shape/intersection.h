// Overlap of two convex polyhedra: the hot kernel of the DEM contact law.
//
// The overlap A ∩ B is built by clipping a box (the intersection of the two bounding boxes, enlarged)
// by the face planes of A and B that can cut it; planes whose half-space contains the whole box, or
// the whole other body, are skipped (this is exact: see docs/kernel.md). The result gives the overlap
// volume and centroid, and the segments where the two surfaces cross (the edges of the overlap that
// separate a face of A from a face of B), to which the contact normal is fitted.
#pragma once
#include <vector>

#include "ballast/shape/convex_polyhedron.h"

namespace ballast {

// A read-only view of a convex polyhedron placed in the common frame: its vertices, outward face
// planes and bounding box. The DEM keeps these per body per step so no polyhedron is copied.
struct PolyhedronView {
  std::span<const Vec3> vertices;
  std::span<const Plane> planes;
  Aabb bounds;
  static PolyhedronView of(const ConvexPolyhedron& p) { return {p.vertices(), p.planes(), p.bounds()}; }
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
