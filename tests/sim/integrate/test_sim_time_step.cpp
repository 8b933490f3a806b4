// The critical time step from the current contacts: it is the stability limit of the leap-frog, for
// a rod whose fastest mode is a rotation (where bounds that pair the smallest moment of inertia with
// every lever are many times too small).
#include <catch2/catch.hpp>

#include "ballast/sim/sim_error.h"
#include "sim_fixtures.h"

using namespace ballast;
using namespace ballast::sim;
using namespace ballast::sim::test;

namespace {

// A 60 x 8 x 8 mm rod (long along x) clamped at both ends between fixed blocks, every block pressed
// 0.1 mm into it, no gravity, no damping; it starts rocking about y. Its fastest mode is that
// pitching (the end contacts act through 26 mm levers), then the vertical bounce.
World clamped_rod() {
  World w;
  const int rock = w.materials.add(material("rock", 2e10, 2e4, 40.0));  // pair k_v 1e10 N/m^3, k_s 1e4 N/m
  const double L = 0.06, t = 0.008, s = 0.008, delta = 1e-4;
  const int rod = add_rock(w, box(L, t, t, Vec3(-0.5 * L, -0.5 * t, -0.5 * t)), rock);
  for (double x : {-0.5 * L, 0.5 * L - s}) {
    w.add(make_body(box(s, 0.02, 0.01, Vec3(x, -0.01, -0.5 * t - 0.01 + delta)), rock, BodyKind::fixed, 0.0));
    w.add(make_body(box(s, 0.02, 0.01, Vec3(x, -0.01, 0.5 * t - delta)), rock, BodyKind::fixed, 0.0));
  }
  Body& b = w.bodies[rod];
  b.w = Vec3(0.0, 30.0, 0.0);  // the ends swing by ±0.034 mm, a third of the overlap
  b.L = b.rotation() * b.inertia_kg_m2.cwiseProduct(b.rotation().transpose() * b.w);
  return w;
}

double kinetic(const World& w) {
  double e = 0.0;
  for (const auto& b : w.bodies)
    if (b.dynamic()) e += 0.5 * b.mass_kg * b.v.squaredNorm() + 0.5 * b.w.dot(b.L);
  return e;
}

EngineSettings free_settings(double dt) {
  EngineSettings s;
  s.gravity_m_s2.setZero();
  s.damping = 0.0;
  s.dt_s = dt;
  s.on_unstable = UnstablePolicy::warn;  // keep the step we set
  s.blowup_factor = 1e30;
  return s;
}

// The largest kinetic energy over `steps` steps at dt, relative to the start.
double max_kinetic_growth(double dt, int steps) {
  Simulation sim(clamped_rod(), free_settings(dt));
  const double e0 = kinetic(sim.world());
  double e = 0.0;
  for (int k = 0; k < steps; ++k) {
    sim.step();
    e = std::max(e, kinetic(sim.world()));
  }
  return e / e0;
}

// The pitching frequency of the rod, rad/s, from the zero crossings of its angular velocity over
// `steps` steps at dt (far below the critical step).
double measured_pitch_frequency(double dt, int steps) {
  Simulation sim(clamped_rod(), free_settings(dt));
  double prev = sim.world().bodies[0].w.y(), first = -1.0, last = 0.0;
  int half_periods = 0;
  for (int k = 0; k < steps; ++k) {
    sim.step();
    const double wy = sim.world().bodies[0].w.y();
    if ((prev > 0.0) != (wy > 0.0)) {
      if (first < 0.0)
        first = sim.world().time_s;
      else
        ++half_periods, last = sim.world().time_s;
    }
    prev = wy;
  }
  return half_periods > 0 ? M_PI * half_periods / (last - first) : 0.0;
}

}  // namespace

TEST_CASE("the critical step of a rocking rod is where the leap-frog becomes unstable", "[sim][time-step]") {
  Simulation probe(clamped_rod(), free_settings(1e-7));
  probe.step();  // the first step measures the contacts
  REQUIRE(probe.real_contacts() == 4);
  const double dt_c = probe.contact_dt();
  REQUIRE(std::isfinite(dt_c));
  // Pitching: 4 contacts of k_n = k_v A (A = 64 mm^2) at 26 mm from the centre, I_y = m (L^2 + t^2) / 12;
  // and the frequency the rod actually rocks at. The estimate may only err on the safe side (the
  // patches' tilt stiffness adds a little).
  const Body& rod = probe.world().bodies[0];
  const double kn = 1e10 * 64e-6, lever = 0.026, L = 0.06, t = 0.008;
  const double omega_pitch = std::sqrt(4.0 * kn * lever * lever / (rod.mass_kg * (L * L + t * t) / 12.0));
  CHECK(dt_c <= 2.0 / omega_pitch);
  CHECK(dt_c >= 0.98 * 2.0 / omega_pitch);
  const double omega = measured_pitch_frequency(0.02 * dt_c, 20000);
  CHECK(omega == Approx(omega_pitch).epsilon(0.03));
  CHECK(dt_c <= 2.0 / omega);
  CHECK(dt_c >= 0.98 * 2.0 / omega);
  // At mid-steps the leap-frog's kinetic energy swings above the true one, by 1 / (1 − (ω dt / 2)²) for
  // an oscillator: 4/3 at the default dt_safety 0.5. Below the estimate the rocking stays bounded; a
  // little above it, it grows without bound.
  CHECK(max_kinetic_growth(0.5 * dt_c, 2000) < 4.0 / 3.0);
  CHECK(max_kinetic_growth(0.9 * dt_c, 2000) < 6.0);  // 1 / (1 − 0.9²) = 5.3 at ω dt = 1.8
  CHECK(max_kinetic_growth(1.15 * dt_c, 400) > 30.0);  // until the rod breaks loose
}

TEST_CASE("an adapted step drops at a stiff contact and grows back when it ends", "[sim][time-step]") {
  Simulation probe(clamped_rod(), free_settings(1e-7));
  probe.step();
  const double dt_c = probe.contact_dt();
  EngineSettings s = free_settings(1e-4);  // above the clamped rod's critical step, below the a-priori one
  s.on_unstable = UnstablePolicy::adapt;
  REQUIRE(s.dt_s > dt_c);
  Simulation sim(clamped_rod(), s);
  sim.step();  // the first step checks
  CHECK(sim.world().dt_s == Approx(s.dt_safety * dt_c).epsilon(1e-9));
  REQUIRE(sim.notices().size() == 1);
  CHECK(sim.notices()[0].find("time step reduced") != std::string::npos);
  for (int k = 1; k < 3 * s.dt_check_every; ++k) sim.step();
  CHECK(sim.world().dt_s == Approx(s.dt_safety * dt_c).epsilon(1e-9));  // still clamped: it stays
  sim.world().remove_if([](const Body& b) { return b.kind == BodyKind::fixed; });
  for (int k = 0; k < s.dt_check_every + 1; ++k) sim.step();
  CHECK(sim.world().dt_s == s.dt_s);  // free: back to the step that was set, never above it
}

TEST_CASE("the contact patch of two cubes face to face is their shared square, area and second moment",
          "[sim][time-step]") {
  World w;
  w.materials.add(material("rock", 2e9, 1e5, 30.0));
  const double a = 0.02, b = 0.012, delta = 1e-5;
  add_rock(w, cube(a));
  add_rock(w, cube(b, Vec3(a - delta, 0.003, 0.005)));  // a 12 mm face inside a 20 mm one
  EngineSettings s;
  s.gravity_m_s2.setZero();
  Simulation sim(std::move(w), s);
  sim.step();  // a check step: the law measures the patches
  REQUIRE(sim.real_contacts() == 1);
  REQUIRE(sim.world().contact_patches.size() == sim.world().contacts.size());
  const ContactPatch& p = sim.world().contact_patches.front();
  CHECK(p.area_m2 == Approx(b * b).epsilon(1e-9));
  // A square of side b: b²/12 about both in-plane axes, nothing along the normal x.
  const Mat3 S = p.second_moment_m2;
  CHECK(S(1, 1) == Approx(b * b / 12.0).epsilon(1e-9));
  CHECK(S(2, 2) == Approx(b * b / 12.0).epsilon(1e-9));
  CHECK(std::abs(S(0, 0)) < 1e-12 * b * b);
  CHECK(std::abs(S(1, 2)) < 1e-12 * b * b);
}

namespace {
// One free 10 mm rock in space moving at `speed` along x: no contact, no gravity.
Simulation lone_rock(double speed) {
  World w;
  w.materials.add(material("rock", 2e10, 2e4, 40.0));
  const int rock = add_rock(w, cube(0.01));
  w.bodies[rock].v = Vec3(speed, 0.0, 0.0);
  EngineSettings s;
  s.gravity_m_s2.setZero();
  s.dt_s = 1e-6;
  return Simulation(std::move(w), s);
}
}  // namespace

TEST_CASE("a run whose energy ledger overflows stops before the step, with the state as it was", "[sim][time-step]") {
  // 1e160 m/s is a finite speed whose kinetic energy, 1/2 m v^2 ~ 1e317 J, no double holds.
  Simulation sim = lone_rock(1e160);
  const Vec3 x0 = sim.world().bodies[0].x;
  Vec3 before = x0;
  int steps = 0;
  bool stopped = false;
  for (; steps < 3 && !stopped; ++steps) {
    before = sim.world().bodies[0].x;
    try {
      sim.step();
    } catch (const RunError& e) {
      stopped = true;
      CHECK(std::string(e.what()).find("the energy ledger is not finite") != std::string::npos);
    }
  }
  REQUIRE(stopped);
  CHECK(steps <= 2);  // the ledger is summed in the first step; the second one's check sees it
  // The step that found it moved nothing: a checkpoint written now holds the last good state.
  CHECK(sim.world().bodies[0].x == before);
  CHECK(sim.world().bodies[0].x.allFinite());
  // The same rock at 1e3 m/s runs on, its ledger finite and balanced.
  Simulation ok = lone_rock(1e3);
  for (int k = 0; k < 10; ++k) ok.step();
  CHECK(std::isfinite(ok.world().energy.kinetic_J));
  CHECK(ok.world().bodies[0].x.x() - x0.x() == Approx(1e3 * 10 * 1e-6).epsilon(1e-9));
}

TEST_CASE("a run whose state turns non-finite stops before the step, naming the body", "[sim][time-step]") {
  Simulation sim = lone_rock(1.0);
  sim.step();
  sim.world().bodies[0].v.y() = std::nan("");
  const Vec3 x = sim.world().bodies[0].x;
  CHECK_THROWS_WITH(sim.step(), Catch::Contains("non-finite force or state on body"));
  CHECK(sim.world().bodies[0].x == x);
}
