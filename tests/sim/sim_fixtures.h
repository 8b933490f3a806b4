// Small worlds with known answers for the engine's tests.
#pragma once
#include <cmath>

#include "ballast/sim/engine.h"
#include "ballast/sim/walls.h"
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

// Fixed facets (their solids) of material `material`.
inline void add_facets(World& w, const std::vector<Facet>& facets, int material, double thickness = 0.05) {
  const auto solids = facet_solids(facets, thickness);
  for (size_t i = 0; i < solids.size(); ++i) {
    Body b = make_body(solids[i], material, BodyKind::fixed, 0.0);
    b.facet = true;
    b.facet_normal_local = b.q.conjugate() * facets[i].normal();
    w.add(std::move(b));
  }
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

}  // namespace ballast::sim::test
