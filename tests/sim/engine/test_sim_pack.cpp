// A small pack settling under gravity in a box of facets: statics, thread independence.
#include <catch2/catch.hpp>
#include <omp.h>

#include "sim_fixtures.h"

using namespace ballast;
using namespace ballast::sim;
using namespace ballast::sim::test;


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
    return state_of(sim.world());
  };
  const auto one = run(1);
  const auto two = run(2);
  omp_set_num_threads(omp_get_num_procs());
  CHECK(one == two);
}
