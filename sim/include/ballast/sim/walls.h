// Walls as exact solids, so that rock–wall contacts use the same exact overlap as rock–rock ones.
//
// A triangular facet (vertices counter-clockwise seen from the side the rocks are on) becomes the
// solid behind it: the triangle extruded against its normal by `thickness_m`, its side faces
// perpendicular to the facet, or — towards every facet of the same wall set in another plane that
// shares a vertex with it — on the plane of equal depth behind both (for an edge shared by two
// facets, the plane bisecting them along it), so that neighbouring facets' solids meet without gap or
// overlap, also behind corners where three planes meet. A rock pressing into a facet therefore sees exactly the steel behind that facet; the
// contact normal is the facet's plane normal (the least-squares plane through the surface crossing
// of a flat face is that face's plane). No facet "thickness" enters the force: only the overlap
// volume does, and the thickness only bounds how deep a rock may go before it would pass through.
#pragma once
#include <array>
#include <vector>

#include "ballast/shape/convex_polyhedron.h"

namespace ballast::sim {

struct Facet {
  std::array<Vec3, 3> v;  // counter-clockwise seen from the front (the rocks' side)
  Vec3 normal() const { return (v[1] - v[0]).cross(v[2] - v[0]).normalized(); }
};

// Solids behind each facet of a set (edges shared between facets of the set are bisected).
std::vector<ConvexPolyhedron> facet_solids(const std::vector<Facet>& facets, double thickness_m);

// The regular prism tube made of triangles: `segments` rectangular sides (two triangles each) of a
// prism whose corners lie on the circle of radius `corner_radius_m` (as Yade's facetCylinder), axis
// along z from z0 to z0 + height, normals pointing inwards. The first corner is at angle 0.
std::vector<Facet> prism_tube_facets(double corner_radius_m, double height_m, int segments, double z0_m = 0.0);

// The polygon closing that prism at height z (a fan of triangles from the axis), normal +z when
// `facing_up` (a floor), else -z (a lid). Its rim edges coincide with the tube's, so they are bisected.
std::vector<Facet> prism_cap_facets(double corner_radius_m, int segments, double z_m, bool facing_up = true);

// A square of side `size_m` centred on `centre` with outward normal `normal`, as two triangles.
std::vector<Facet> square_facets(const Vec3& centre, const Vec3& normal, double size_m);

}  // namespace ballast::sim
