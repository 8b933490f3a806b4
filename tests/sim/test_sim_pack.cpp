// A small pack settling under gravity in a box of facets: statics, thread independence.
#include <catch2/catch.hpp>
#include <omp.h>

#include "sim_fixtures.h"

using namespace ballast;
using namespace ballast::sim;
using namespace ballast::sim::test;

namespace {

// 48 random 10–14-face rocks of about 12 mm on a 4 x 4 x 3 lattice in a 60 mm square box whose side
// walls are frictionless (so that the floor alone carries the weight).
World box_pack() {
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

EngineSettings settling() {
  EngineSettings s;
  s.damping = 0.7;
  s.dt_s = 2.5e-5;
  return s;
}

}  // namespace

TEST_CASE("a settled pack: the floor carries its weight within 0.5 %", "[sim][pack]") {
  Simulation sim(box_pack(), settling());
  const double weight = sim.world().dynamic_mass_kg() * 9.81;
  for (int k = 0; k < 60000 && !(k > 2000 && sim.world().energy.kinetic_J < 1e-12); ++k) sim.step();
  const World& w = sim.world();
  INFO("kinetic energy " << w.energy.kinetic_J << " J, real contacts " << sim.real_contacts());
  CHECK(w.energy.kinetic_J < 1e-12);
  Vec3 floor = Vec3::Zero();
  for (const auto& b : w.bodies)
    if (b.kind == BodyKind::fixed && b.material == 2) floor += b.force;
  // The floor pushes up with the weight: the rocks push it down with the same force.
  CHECK(-floor.z() == Approx(weight).epsilon(0.005));
  CHECK(std::abs(wall_force(w).z() - floor.z()) < 1e-9 * weight);  // frictionless sides carry none
  // Nothing fell out, and the pack lies below its initial top.
  for (const auto& b : w.bodies)
    if (b.dynamic()) CHECK((b.x.z() > 0.0 && b.x.z() < 0.06 && std::abs(b.x.x()) < 0.03 && std::abs(b.x.y()) < 0.03));
}

TEST_CASE("results do not depend on the number of threads, bit for bit", "[sim][pack]") {
  auto run = [](int threads) {
    omp_set_num_threads(threads);
    Simulation sim(box_pack(), settling());
    for (int k = 0; k < 600; ++k) sim.step();
    std::vector<double> state;
    for (const auto& b : sim.world().bodies) {
      for (int i = 0; i < 3; ++i) state.insert(state.end(), {b.x(i), b.v(i), b.L(i)});
      state.insert(state.end(), {b.q.w(), b.q.x(), b.q.y(), b.q.z()});
    }
    return state;
  };
  const auto one = run(1);
  const auto two = run(2);
  omp_set_num_threads(omp_get_num_procs());
  CHECK(one == two);
}
