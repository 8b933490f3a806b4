// Coulomb friction per contact: a block on an incline (gravity tilted by θ over a flat facet floor).
#include <catch2/catch.hpp>

#include "sim_fixtures.h"

using namespace ballast;
using namespace ballast::sim;
using namespace ballast::sim::test;

namespace {

struct Incline {
  Vec3 x0, x, v;
};

// A 20 mm cube on a floor with gravity tilted by theta about y; friction 0.5 (26.57°). With
// `bystander`, a second cube on a second floor far away slides in another direction at the same time.
Incline block_on_incline(double theta_deg, bool bystander, double damping = 0.0, double seconds = 0.1) {
  World w;
  const double mu = 0.5;
  const int rock = w.materials.add(material("rock", 2e10, 2e6, std::atan(mu) * 180.0 / M_PI));
  add_facets(w, square_facets(Vec3::Zero(), Vec3::UnitZ(), 0.3), rock);
  const double a = 0.02, m = 2700.0 * a * a * a;
  const double g = 9.81, th = theta_deg * M_PI / 180.0;
  // Start at the static overlap of the normal load, so the block does not bounce.
  const double delta = m * g * std::cos(th) / (1e10 * a * a);
  const int block = add_rock(w, cube(a, Vec3(-0.5 * a, -0.5 * a, -delta)), rock);
  if (bystander) {
    add_facets(w, square_facets(Vec3(1.0, 1.0, 0.0), Vec3::UnitZ(), 0.3), rock);
    const int other = add_rock(w, box(0.03, 0.02, 0.01, Vec3(0.985, 0.99, -delta)), rock);
    w.bodies[other].v = Vec3(-0.3, 0.2, 0.0);
  }
  EngineSettings s;
  s.gravity_m_s2 = g * Vec3(std::sin(th), 0.0, -std::cos(th));
  s.damping = damping;
  s.dt_s = 2e-5;  // fixed: the a-priori step depends on the smallest rock, and the bystander is smaller
  Simulation sim(std::move(w), s);
  Incline out;
  out.x0 = sim.world().bodies[block].x;
  const int steps = static_cast<int>(seconds / sim.world().dt_s);
  for (int k = 0; k < steps; ++k) sim.step();
  out.x = sim.world().bodies[block].x;
  out.v = sim.world().bodies[block].v;
  return out;
}

}  // namespace

TEST_CASE("a block on an incline sticks below the friction angle", "[sim][friction]") {
  for (bool bystander : {false, true}) {
    // Damped, so that the elastic rocking set off at the start dies out; sticking is what is tested.
    const Incline r = block_on_incline(20.0, bystander, 0.3);  // tan 20° = 0.36 < 0.5
    INFO("bystander " << bystander);
    CHECK((r.x - r.x0).norm() < 1e-4 * 0.02);  // elastic shear deflection only
    CHECK(r.v.norm() < 1e-4);
  }
}

TEST_CASE("a block on an incline slides above the friction angle with a = g (sin θ - μ cos θ)", "[sim][friction]") {
  const double th = 35.0 * M_PI / 180.0, T = 0.1;
  const double a = 9.81 * (std::sin(th) - 0.5 * std::cos(th));
  const Incline alone = block_on_incline(35.0, false, 0.0, T);
  const Incline with = block_on_incline(35.0, true, 0.0, T);
  // Sliding sets in after the elastic shear builds up (a fraction of a millisecond).
  CHECK(alone.v.x() == Approx(a * T).epsilon(0.02));
  CHECK(std::abs(alone.v.y()) < 1e-4 * alone.v.x());
  CHECK((alone.x - alone.x0).x() == Approx(0.5 * a * T * T).epsilon(0.03));
  // An unrelated block elsewhere changes nothing, bit for bit (no state shared between contacts).
  CHECK(with.x == alone.x);
  CHECK(with.v == alone.v);
}
