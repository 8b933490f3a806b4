// Inertial mass scaling (EngineSettings::inertia_floor): a body whose critical step would set the
// time step below the floor has its inertia raised by exactly the factor that brings its step to the
// floor, with its momentum kept and the kinetic energy removed booked; its weight is not scaled.
#include <catch2/catch.hpp>

#include "sim_fixtures.h"

using namespace ballast;
using namespace ballast::sim;
using namespace ballast::sim::test;

namespace {

EngineSettings floor_settings(double floor) {
  EngineSettings s;
  s.inertia_floor = floor;
  return s;
}

}  // namespace

TEST_CASE("inertia floor: scale_inertia keeps linear and angular momentum and books the kinetic energy it removes",
          "[sim][time_step]") {
  World w;
  w.materials.add(material("rock", 2e10, 2e4, 30.0));
  const int i = add_rock(w, box(0.004, 0.002, 0.001), 0);
  Body& b = w.bodies[i];
  b.v = Vec3(0.3, -0.2, 0.1);
  b.w = Vec3(5.0, 0.0, -3.0);
  b.L = b.rotation() * b.inertia_kg_m2.cwiseProduct(b.rotation().transpose() * b.w);
  const Vec3 p0 = b.inertial_mass_kg() * b.v, L0 = b.L;
  const double e0 = 0.5 * b.inertial_mass_kg() * b.v.squaredNorm() + 0.5 * b.L.dot(b.w);
  w.scale_inertia(i, 4.0);
  CHECK(b.inertia_scale == 4.0);
  CHECK((b.inertial_mass_kg() * b.v - p0).norm() < 1e-15 * p0.norm());
  CHECK((b.L - L0).norm() == 0.0);
  // ω = I⁻¹ L with the scaled moments
  const Vec3 w_expected = b.rotation() * (b.rotation().transpose() * b.L).cwiseQuotient(b.inertial_moments_kg_m2());
  CHECK((b.w - w_expected).norm() < 1e-12 * w_expected.norm());
  const double e1 = 0.5 * b.inertial_mass_kg() * b.v.squaredNorm() + 0.5 * b.L.dot(b.w);
  CHECK(e1 == Approx(e0 / 4.0).epsilon(1e-12));
  CHECK(w.energy.inertia_scaling_J == Approx(0.75 * e0).epsilon(1e-12));
  CHECK(b.mass_kg == Approx(2700.0 * 0.004 * 0.002 * 0.001).epsilon(1e-12));  // the weight's mass is untouched
}

TEST_CASE("inertia floor: a body added with an a-priori step below the floor is scaled to it and the step stays at the floor",
          "[sim][time_step]") {
  World w;
  w.materials.add(material("rock", 2e10, 2e4, 30.0));
  add_rock(w, box(0.02, 0.02, 0.02), 0);
  EngineSettings s = floor_settings(1.0);
  s.gravity_m_s2.setZero();
  s.damping = 0.0;
  s.blowup_factor = 1e30;  // the small body's motion is given, not put in by work
  Simulation sim(std::move(w), s);
  const double floor = sim.world().dt_floor_s;
  REQUIRE(floor == sim.world().dt_s);  // f = 1: the starting step
  const int small = add_rock(sim.world(), box(0.002, 0.002, 0.002, Vec3(0.1, 0.0, 0.0)), 0);
  {
    Body& b = sim.world().bodies[small];
    b.v = Vec3(1.0, 0.0, 0.0);
    b.w = Vec3(0.0, 0.0, 50.0);
    b.L = b.rotation() * b.inertia_kg_m2.cwiseProduct(b.rotation().transpose() * b.w);
  }
  const Body before = sim.world().bodies[small];
  const double crit = sim.a_priori_dt(before);
  const double safe = floor / s.dt_safety;
  REQUIRE(crit < 0.5 * safe);  // a 2 mm cube beside a 20 mm one: about sqrt(10) times shorter
  const double kinetic0 = 0.5 * before.inertial_mass_kg() * before.v.squaredNorm() + 0.5 * before.L.dot(before.w);
  sim.step();
  const Body& b = sim.world().bodies[small];
  CHECK(b.inertia_scale == Approx((safe / crit) * (safe / crit)).epsilon(1e-9));
  CHECK(sim.a_priori_dt(b) >= safe);
  CHECK(sim.world().dt_s >= floor);
  CHECK((b.inertial_mass_kg() * b.v - before.mass_kg * before.v).norm() < 1e-12 * before.mass_kg);
  CHECK((b.L - before.L).norm() < 1e-12 * before.L.norm());
  // Free flight, no forces: what the scaling removed plus what is left is what there was.
  CHECK(sim.world().energy.kinetic_J + sim.world().energy.inertia_scaling_J == Approx(kinetic0).epsilon(1e-9));
  CHECK(sim.world().bodies[0].inertia_scale == 1.0);  // the body that set the floor is left alone
}

TEST_CASE("inertia floor: a scaled body rests on its support with its true weight", "[sim][time_step]") {
  World w;
  const int rock = w.materials.add(material("rock", 2e10, 2e4, 30.0));
  // Two fixed slabs: the large cube's, and the small cube's (so its reaction is measured alone).
  w.add(make_body(box(0.04, 0.04, 0.01, Vec3(-0.02, -0.02, -0.01)), rock, BodyKind::fixed, 0.0));
  const int slab = w.add(make_body(box(0.01, 0.01, 0.01, Vec3(0.05, -0.005, -0.01)), rock, BodyKind::fixed, 0.0));
  add_rock(w, box(0.02, 0.02, 0.02, Vec3(-0.01, -0.01, 1e-4)), rock);
  EngineSettings s = floor_settings(1.0);
  s.damping = 0.8;
  Simulation sim(std::move(w), s);
  const int small = add_rock(sim.world(), box(0.003, 0.003, 0.003, Vec3(0.0535, -0.0015, 1e-4)), rock);
  for (int k = 0; k < 20000; ++k) sim.step();
  const Body& b = sim.world().bodies[small];
  REQUIRE(b.inertia_scale > 4.0);  // scaled (a-priori, then possibly on its contact)
  const double weight = b.mass_kg * 9.81;
  CHECK(sim.world().bodies[slab].force.z() == Approx(-weight).epsilon(1e-3));
  CHECK(b.v.norm() < 1e-4);
  CHECK(b.x.z() == Approx(0.0015).margin(1e-4));  // resting on the slab, not through it
}
