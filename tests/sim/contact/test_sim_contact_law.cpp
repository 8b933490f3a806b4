// The volumetric contact law on configurations with exact answers.
#include <catch2/catch.hpp>

#include "sim_fixtures.h"

using namespace ballast;
using namespace ballast::sim;
using namespace ballast::sim::test;

TEST_CASE("two cubes face to face: F = k_v V along the face normal at the overlap centroid", "[sim][contact]") {
  World w;
  w.materials.add(material("rock", 2e9, 1e5, 30.0));  // pair: k_v = 1e9 N/m^3 (series)
  // B's face lies inside A's, so the surfaces cross in one planar loop (B's section in A's face).
  const double a = 0.02, b = 0.012, delta = 0.0007;
  const int i = add_rock(w, cube(a));
  const int j = add_rock(w, cube(b, Vec3(a - delta, 0.003, 0.005)));
  EngineSettings s;
  s.gravity_m_s2.setZero();
  s.damping = 0.0;
  Simulation sim(std::move(w), s);
  sim.step();
  const World& r = sim.world();
  REQUIRE(sim.real_contacts() == 1);
  const Contact& c = r.contacts.front();
  const double V = delta * b * b;
  CHECK(c.volume_m3 == Approx(V).epsilon(1e-12));
  const Vec3 f = c.force_on_b;
  CHECK(f.norm() == Approx(1e9 * V).epsilon(1e-12));
  CHECK(f.normalized().dot(Vec3::UnitX()) == Approx(1.0).epsilon(1e-12));
  const Vec3 centroid(a - 0.5 * delta, 0.003 + 0.5 * b, 0.005 + 0.5 * b);
  CHECK((c.point - centroid).norm() < 1e-12 * a);
  // Newton's third law on the bodies; torque about each centroid from the lever arm.
  CHECK((r.bodies[i].force + r.bodies[j].force).norm() < 1e-12 * f.norm());
  CHECK((r.bodies[j].torque - (c.point - r.bodies[j].x).cross(f)).norm() < 1e-12 * f.norm() * a);
}

TEST_CASE("a cube pressed into a wall facet gets the facet's normal and k_v V", "[sim][contact]") {
  World w;
  const int rock = w.materials.add(material("rock", 1e9, 1e5, 30.0));
  const int steel = w.materials.add(material("steel", 1e9, 1e5, 30.0));
  w.materials.set_pair(rock, steel, 3e9, 1e5, 20.0);  // an explicit pair overrides the series rule
  add_facets(w, square_facets(Vec3::Zero(), Vec3::UnitZ(), 0.2), steel);
  const double a = 0.02, delta = 0.0004;
  // Straddling the diagonal shared by the two triangles: their solids must not double count.
  add_rock(w, cube(a, Vec3(-0.5 * a, -0.5 * a, -delta)), rock);
  EngineSettings s;
  s.gravity_m_s2.setZero();
  Simulation sim(std::move(w), s);
  sim.step();
  const double V = delta * a * a;
  double vol = 0.0;
  Vec3 f = Vec3::Zero();
  for (const auto& c : sim.world().contacts)
    if (c.real) {
      vol += c.volume_m3;
      f += sim.world().bodies[c.b].dynamic() ? c.force_on_b : Vec3(-c.force_on_b);
      CHECK(std::abs(c.state.normal.z()) == Approx(1.0).epsilon(1e-14));
    }
  CHECK(vol == Approx(V).epsilon(1e-10));
  CHECK(f.z() == Approx(3e9 * V).epsilon(1e-10));
  CHECK(std::hypot(f.x(), f.y()) < 1e-12 * f.z());
}

TEST_CASE("elastic collision without damping conserves energy within 1 % and momentum to round-off",
          "[sim][contact]") {
  Rng rng(5);
  World w;
  w.materials.add(material("rock", 2e10, 0.0, 0.0));  // frictionless: an elastic collision
  const auto pa = random_tangent_polyhedron(rng, 16, Vec3(0.013, 0.011, 0.009));
  const auto pb = random_tangent_polyhedron(rng, 20, Vec3(0.012, 0.012, 0.010));
  const int ia = add_rock(w, pa.translated(Vec3(-0.045, 0.002, 0.001)));
  const int ib = add_rock(w, pb.translated(Vec3(0.045, -0.001, 0.0)));
  // Peak overlap about 1 % of a rock's volume, as in a pack. (The law is not derived from a potential —
  // the normal comes from the crossing loop — so deep, fast impacts lose a few per cent: 4.5 % at
  // ten times this overlap.)
  w.bodies[ia].v = Vec3(0.25, 0.0, 0.01);
  w.bodies[ib].v = Vec3(-0.2, 0.005, 0.0);
  EngineSettings s;
  s.gravity_m_s2.setZero();
  s.damping = 0.0;
  s.dt_safety = 0.2;
  Simulation sim(std::move(w), s);
  const Vec3 p0 = momentum(sim.world());
  const double e0 = sim.world().energy.kinetic_J;
  bool touched = false;
  for (int k = 0; k < 200000; ++k) {
    sim.step();
    touched |= sim.real_contacts() > 0;
    if (touched && sim.real_contacts() == 0) break;
  }
  REQUIRE(touched);
  REQUIRE(sim.real_contacts() == 0);
  const auto& e = sim.world().energy;
  CHECK(e.kinetic_J == Approx(e0).epsilon(0.01));
  CHECK(e.friction_J == 0.0);
  CHECK(std::abs(e.residual()) < 0.01);
  CHECK((momentum(sim.world()) - p0).norm() < 1e-12 * p0.norm() + 1e-15);
  // The bodies do turn (the contact was off-centre), so the rotational part was exercised.
  const auto& b = sim.world().bodies;
  CHECK(b[0].w.norm() + b[1].w.norm() > 0.0);
}
