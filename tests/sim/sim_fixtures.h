// Small worlds with known answers for the engine's tests.
#pragma once
#include <cmath>

#include "ballast/sim/engine.h"
#include "ballast/sim/walls.h"
#include "ballast/sim/scene.h"
#include "shape_fixtures.h"

namespace ballast::sim::test {

using ballast::test::box;
using ballast::test::cube;

inline Material material(const std::string& name, double kv, double ks, double phi_deg, double density = 2700.0) {
  Material m;
  m.name = name;
  m.kv_N_m3 = kv;
  m.ks_N_m = ks;
  m.friction_deg = phi_deg;
  m.density_kg_m3 = density;
  return m;
}

inline int add_rock(World& w, const ConvexPolyhedron& p, int material = 0) {
  return w.add(make_body(p, material, BodyKind::dynamic, w.materials[material].density_kg_m3));
}

// Fixed facets (their solids) of material `material`: the scene loader's own function.
inline void add_facets(World& w, const std::vector<Facet>& facets, int material, double thickness = 0.05) {
  add_wall_facets(w, facets, material, thickness);
}

// Sum of the forces on the fixed bodies (what the walls carry), N.
inline Vec3 wall_force(const World& w) {
  Vec3 f = Vec3::Zero();
  for (const auto& b : w.bodies)
    if (b.kind == BodyKind::fixed) f += b.force;
  return f;
}

inline Vec3 momentum(const World& w) {
  Vec3 p = Vec3::Zero();
  for (const auto& b : w.bodies)
    if (b.dynamic()) p += b.mass_kg * b.v;
  return p;
}

// 48 random 10–14-face rocks of about 12 mm on a 4 x 4 x 3 lattice in a 60 mm square box whose side
// walls are frictionless (so that the floor alone carries the weight).
inline World box_pack() {
  World w;
  const int rock = w.materials.add(material("rock", 1e9, 4e5, 30.0));
  const int wall = w.materials.add(material("wall", 1e9, 4e5, 0.0));
  const int floor = w.materials.add(material("floor", 1e9, 4e5, 30.0));
  const double L = 0.06;
  add_facets(w, square_facets(Vec3(0, 0, 0), Vec3::UnitZ(), L), floor);
  add_facets(w, square_facets(Vec3(-0.5 * L, 0, 0.5 * L), Vec3::UnitX(), L), wall);
  add_facets(w, square_facets(Vec3(0.5 * L, 0, 0.5 * L), -Vec3::UnitX(), L), wall);
  add_facets(w, square_facets(Vec3(0, -0.5 * L, 0.5 * L), Vec3::UnitY(), L), wall);
  add_facets(w, square_facets(Vec3(0, 0.5 * L, 0.5 * L), -Vec3::UnitY(), L), wall);
  Rng rng(11);
  for (int k = 0; k < 48; ++k) {
    const int ix = k % 4, iy = (k / 4) % 4, iz = k / 16;
    const auto p = random_tangent_polyhedron(rng, 10 + k % 5, Vec3(0.005, 0.0045, 0.004));
    const Mat3 R = random_rotation(rng).toRotationMatrix();
    add_rock(w, p.transformed(R, Vec3(-0.0225 + 0.015 * ix, -0.0225 + 0.015 * iy, 0.012 + 0.016 * iz)), rock);
  }
  return w;
}

inline EngineSettings settling() {
  EngineSettings s;
  s.damping = 0.7;
  s.dt_s = 2.5e-5;
  return s;
}


// The state of every body, bit for bit.
inline std::vector<double> state_of(const World& w) {
  std::vector<double> state;
  for (const auto& b : w.bodies) {
    for (int i = 0; i < 3; ++i) state.insert(state.end(), {b.x(i), b.v(i), b.L(i), b.w(i)});
    state.insert(state.end(), {b.q.w(), b.q.x(), b.q.y(), b.q.z()});
  }
  return state;
}

}  // namespace ballast::sim::test
