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
    if (b.dynamic()) p += b.inertial_mass_kg() * b.v;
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

// nx x ny x nz random 10–14-face rocks of about 10 mm on a lattice of `spacing_m` (less than their size,
// so that neighbours overlap from the start and push apart) in an open box: a floor and four
// frictionless side walls, `margin_m` beyond the lattice's outer centres.
inline World crowded_pack(int nx, int ny, int nz, double spacing_m, std::uint64_t seed, double margin_m = 0.008) {
  World w;
  const int rock = w.materials.add(material("rock", 1e9, 4e5, 30.0));
  Material steel = material("wall", 1e9, 4e5, 0.0);
  steel.crushable = false;
  const int wall = w.materials.add(steel);
  const double lx = (nx - 1) * spacing_m + 2.0 * margin_m, ly = (ny - 1) * spacing_m + 2.0 * margin_m;
  const double h = nz * spacing_m + 2.0 * margin_m, size = std::max({lx, ly, h});
  add_facets(w, square_facets(Vec3::Zero(), Vec3::UnitZ(), size), wall);
  add_facets(w, square_facets(Vec3(-0.5 * lx, 0, 0.5 * size), Vec3::UnitX(), size), wall);
  add_facets(w, square_facets(Vec3(0.5 * lx, 0, 0.5 * size), -Vec3::UnitX(), size), wall);
  add_facets(w, square_facets(Vec3(0, -0.5 * ly, 0.5 * size), Vec3::UnitY(), size), wall);
  add_facets(w, square_facets(Vec3(0, 0.5 * ly, 0.5 * size), -Vec3::UnitY(), size), wall);
  Rng rng(seed);
  const Vec3 origin(-0.5 * (nx - 1) * spacing_m, -0.5 * (ny - 1) * spacing_m, margin_m);
  for (int k = 0; k < nx * ny * nz; ++k) {
    const Vec3 at = origin + spacing_m * Vec3(k % nx, (k / nx) % ny, k / (nx * ny));
    const auto p = random_tangent_polyhedron(rng, 10 + k % 5, Vec3(0.005, 0.0045, 0.004));
    add_rock(w, p.transformed(random_rotation(rng).toRotationMatrix(), at), rock);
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

// Every contact's state, bit for bit, in contact-list order: the pair, this step's result and the
// state carried to the next step (including the mechanisms' per-contact slots). Contacts that are
// neither real nor carry state are left out: which of those the candidate list holds depends on
// when the broad phase last rebuilt, and nothing depends on them.
inline std::vector<double> contact_state_of(const World& w) {
  std::vector<double> state;
  for (const auto& c : w.contacts) {
    if (!c.real && !(c.state.normal.squaredNorm() > 0.0)) continue;
    state.insert(state.end(), {double(c.id_a), double(c.id_b), double(c.real), c.volume_m3, double(c.sliding),
                               c.state.normal_force_N, c.state.normal_energy_J});
    for (const Vec3* v : {&c.point, &c.force_on_b, &c.torque_on_b, &c.state.shear_N, &c.state.normal})
      state.insert(state.end(), v->data(), v->data() + 3);
    state.insert(state.end(), c.state.law_state.begin(), c.state.law_state.end());
  }
  return state;
}

// Where two states first differ: -1 when equal bit for bit (a failing check then names an index, not
// thousands of numbers); the shorter length when one is a prefix of the other.
inline long first_difference(const std::vector<double>& a, const std::vector<double>& b) {
  const std::size_t n = std::min(a.size(), b.size());
  for (std::size_t i = 0; i < n; ++i)
    if (!(a[i] == b[i]) && !(std::isnan(a[i]) && std::isnan(b[i]))) return static_cast<long>(i);
  return a.size() == b.size() ? -1 : static_cast<long>(n);
}

// Every term of the energy ledger.
inline std::vector<double> ledger_of(const World& w) {
  const EnergyLedger& e = w.energy;
  return {e.kinetic_J,  e.potential_J,     e.normal_elastic_J, e.shear_elastic_J, e.damping_J,
          e.friction_J, e.driven_work_J,   e.removed_J,        e.plastic_J,       e.rolling_elastic_J,
          e.placed_J,   e.initial_total_J, e.potential_max_J, e.inertia_scaling_J};
}

}  // namespace ballast::sim::test
