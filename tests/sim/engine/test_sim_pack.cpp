// A small pack settling under gravity in a box of facets: statics, thread independence.
#include <catch2/catch.hpp>
#include <omp.h>

#include "ballast/sim/crushing.h"
#include "ballast/sim/mechanisms/catalogue.h"
#include "sim_fixtures.h"

using namespace ballast;
using namespace ballast::sim;
using namespace ballast::sim::test;


TEST_CASE("a settled pack: the floor carries its weight within 0.5 %", "[sim][pack]") {
  Simulation sim(box_pack(), settling());
  const double weight = sim.world().dynamic_mass_kg() * 9.81;
  // At rest: kinetic energy below 10^-10 of the weight times the box's 60 mm side (about 3e-12 J).
  const double at_rest_J = 1e-10 * weight * 0.06;
  for (int k = 0; k < 60000 && !(k > 2000 && sim.world().energy.kinetic_J < at_rest_J); ++k) sim.step();
  const World& w = sim.world();
  INFO("kinetic energy " << w.energy.kinetic_J << " J, real contacts " << sim.real_contacts());
  CHECK(w.energy.kinetic_J < at_rest_J);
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

// A crowded pack: 576 rocks whose neighbours overlap from the start (about 2400 real contacts of 6600
// candidate pairs), pushing apart in a box, weak enough that some break: every parallel loop is above
// its threshold, and fragments are made while the loops run in parallel.
TEST_CASE("results do not depend on the number of threads, bit for bit, with every loop running in parallel",
          "[sim][pack][threads]") {
  struct Outcome {
    std::vector<double> bodies, contacts, ledger;
    std::vector<std::int64_t> breaks;  // step, parent and fragments of each break
    ThreadUse use;
    std::size_t fewest_bodies = SIZE_MAX, fewest_pairs = SIZE_MAX;
  };
  auto run = [](int threads) {
    omp_set_num_threads(threads);
    EngineSettings s;
    s.damping = 0.7;
    s.dt_s = 2.5e-5;
    Simulation sim(crowded_pack(8, 8, 9, 0.009, 5), s);
    MechanismSettings m;
    m.set("f0_Pa_m", 5e3);  // a fifteenth of the seed's: the squeezed rocks' stresses reach it
    std::vector<BreakEvent> events;
    sim.insert_before("integrate", make_crushing(make_crush_settings(m), &events));
    Outcome out;
    for (int k = 0; k < 250; ++k) {
      sim.step();
      out.fewest_bodies = std::min(out.fewest_bodies, sim.world().bodies.size());
      out.fewest_pairs = std::min(out.fewest_pairs, sim.world().contacts.size());
    }
    out.bodies = state_of(sim.world());
    out.contacts = contact_state_of(sim.world());
    out.ledger = ledger_of(sim.world());
    for (const BreakEvent& e : events) {
      out.breaks.insert(out.breaks.end(), {e.step, e.parent});
      out.breaks.insert(out.breaks.end(), e.fragments.begin(), e.fragments.end());
    }
    out.use = sim.thread_use();
    return out;
  };
  const Outcome one = run(1);
  const Outcome two = run(2);
  omp_set_num_threads(omp_get_num_procs());
  // Every loop is above its threshold at every step...
  CHECK(two.fewest_bodies > std::size_t{kParallelAboveBodies});
  CHECK(two.fewest_pairs > std::size_t{kParallelAboveContacts});
  REQUIRE(two.breaks.size() >= 6 * 2);  // at least two breaks (6 numbers each)
  // ... so with two threads every loop ran on two, and with one on one.
  for (int k = 0; k < kParallelLoops; ++k) {
    INFO(parallel_loop_info(static_cast<ParallelLoop>(k)).stage);
    CHECK(one.use.largest_team[k] == 1);
    CHECK(two.use.largest_team[k] == 2);
  }
  CHECK(one.breaks == two.breaks);
  CHECK(first_difference(one.bodies, two.bodies) == -1);
  CHECK(first_difference(one.contacts, two.contacts) == -1);
  CHECK(first_difference(one.ledger, two.ledger) == -1);
}
