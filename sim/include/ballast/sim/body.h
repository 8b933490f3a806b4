// Bodies of the simulation: rigid convex polyhedra, each with its shape in its principal frame.
//
// Kinds: dynamic bodies move under forces; driven bodies move at a prescribed velocity (the loading
// plate; the velocity may be changed, e.g. reversed, between steps) and their contact force is
// measured; fixed bodies never move (wall facets, the base). A wall facet is a fixed body whose solid
// is the triangle extruded behind it (see walls.h); its contacts take the facet's plane normal.
//
// State conventions (SI): x is the centroid, q the orientation (body frame -> world), v and the
// angular momentum L are at mid-step (leap-frog), w = angular velocity in the world frame.
#pragma once
#include <cstdint>
#include <memory>
#include <vector>

#include "ballast/shape/convex_polyhedron.h"
#include "ballast/shape/intersection.h"

namespace ballast::sim {

enum class BodyKind : std::uint8_t { dynamic = 0, driven = 1, fixed = 2 };
const char* to_string(BodyKind k);

// A shape in its principal frame: centroid at the origin, principal axes along x, y, z.
struct Shape {
  ConvexPolyhedron local;
  double circumradius = 0.0;  // max |vertex|, m: bounds how far a vertex moves when the body turns
  static std::shared_ptr<const Shape> make(ConvexPolyhedron principal_frame_polyhedron);
};

struct Body {
  std::int64_t id = 0;  // stable across crushing and removal; output and contacts are keyed on it
  std::shared_ptr<const Shape> shape;
  int material = 0;
  BodyKind kind = BodyKind::dynamic;
  double mass_kg = 0.0;
  Vec3 inertia_kg_m2 = Vec3::Zero();  // principal moments, body frame
  // Inertial mass scaling (EngineSettings::inertia_floor): the body resists acceleration with
  // inertia_scale x its mass and moments; its weight stays mass_kg g. 1 unless the floor raised it.
  double inertia_scale = 1.0;
  Vec3 x = Vec3::Zero();
  Quat q = Quat::Identity();
  Vec3 v = Vec3::Zero();
  Vec3 L = Vec3::Zero();  // angular momentum, world frame, kg m^2/s
  Vec3 w = Vec3::Zero();  // angular velocity, world frame, rad/s
  Vec3 force = Vec3::Zero(), torque = Vec3::Zero();  // of the current step, before damping
  bool facet = false;
  Vec3 facet_normal_local = Vec3::UnitZ();  // outward normal of the facet's front face (body frame)
  std::int64_t parent = -1;  // the body it broke from, or -1
  int generation = 0;        // times split since the start

  double inertial_mass_kg() const { return inertia_scale * mass_kg; }
  Vec3 inertial_moments_kg_m2() const { return inertia_scale * inertia_kg_m2; }
  bool moves() const { return kind != BodyKind::fixed; }
  bool dynamic() const { return kind == BodyKind::dynamic; }
  Mat3 rotation() const { return q.toRotationMatrix(); }
};

// The body's polyhedron placed in the world frame, refreshed after every move.
struct Placement {
  std::vector<Vec3> vertices;
  std::vector<Plane> planes;
  Aabb bounds;
  void update(const Body& b);
  PolyhedronView view(const Shape& s) const {
    const auto& p = s.local;
    return {vertices, planes, bounds, p.face_start(), p.face_indices(), p.face_neighbours(), p.vertex_face_start(),
            p.vertex_faces()};
  }
};

// Creates a body from a polyhedron given in world coordinates: its shape is stored in the principal
// frame and x, q place it back exactly where it was. Mass and inertia from `density_kg_m3` (0 for
// fixed/driven bodies is allowed: they never feel forces).
Body make_body(const ConvexPolyhedron& world_shape, int material, BodyKind kind, double density_kg_m3);

// The body's polyhedron in world coordinates (for output and crushing; allocates).
ConvexPolyhedron world_polyhedron(const Body& b);

}  // namespace ballast::sim
