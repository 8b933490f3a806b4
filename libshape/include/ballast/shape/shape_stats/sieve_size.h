// Sieve size: the one definition shared by the generator's grading and the Hummel PSD.
//
// Definition ("the smallest square aperture the rock passes", as the intermediate extent of a
// minimal-width box):
//   1. S = the exact minimal width of the convex rock (the smallest distance between two parallel
//      supporting planes). It is attained either at a face normal (face against vertex) or at the
//      common normal of two antipodal edges (edge against edge), and both cases are searched (the
//      edge pairs by walking the Gauss map, in O(E + antipodal pairs) steps). The edge case matters: on generated
//      rocks it is the thinner one for about 40 % of rocks, and ignoring it overstates S by up to
//      26 % and moves I by up to 25 %.
//   2. In the plane perpendicular to that direction, the projected outline's exact minimal width
//      (rotating calipers: attained along an edge of the 2D hull) and the extent perpendicular to it.
//   3. These three extents of the "minimal-width box", sorted, are L >= I >= S. The sieve size is I:
//      moved along its L axis, the rock's cross-section fits the S x I rectangle, hence an I x I
//      square hole. Diagonal passage of plates through the hole is not credited.
// Exact also on shapes made of ties in any orientation (parallel faces and edges: boxes, prisms and the
// fragments cut from them), where rounding breaks the ties at random: directions within 1e-9 rad and
// supports within 1e-9 of an edge's length count as equal (sieve_size.cpp).
// A rock passes a sieve of aperture a if sieve_size < a and is retained on it otherwise.
// Rotation- and translation-invariant; homogeneous of degree 1 under uniform scaling.
#pragma once
#include <span>
#include <vector>

#include "ballast/shape/convex_polyhedron.h"

namespace ballast {

struct SieveBox {
  double large_m = 0.0;             // L
  double intermediate_m = 0.0;      // I: the sieve size
  double small_m = 0.0;             // S
  Vec3 small_axis = Vec3::UnitZ();  // unit direction of the minimal width (step 1)
};

SieveBox minimal_width_box(const ConvexPolyhedron& rock);
// The same for a closed convex mesh not (yet) built as a ConvexPolyhedron: `faces` are loops,
// counter-clockwise seen from outside. Not validated (the generator validates afterwards).
SieveBox minimal_width_box(std::span<const Vec3> vertices, const std::vector<std::vector<int>>& faces);

// The intermediate extent of the minimal-width box, in metres.
double sieve_size_m(const ConvexPolyhedron& rock);

}  // namespace ballast
