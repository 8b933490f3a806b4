// The normal laws on one contact whose overlap is prescribed: a cube's face pressed into a floor
// facet, so that V = A δ exactly and every figure has a closed form.
#include <catch2/catch.hpp>

#include "ballast/sim/mechanisms/catalogue.h"
#include "sim_fixtures.h"

using namespace ballast;
using namespace ballast::sim;
using namespace ballast::sim::test;

namespace {

struct Cycle {
  std::vector<double> depth_m, force_N;  // per step: penetration and normal force
  double plastic_J = 0.0, stored_at_end_J = 0.0;
};

// Moves a 20 mm cube pressed into a floor facet through the depths `depth_m`, one per step, by setting
// its position and velocity before every step (so the law sees exactly that overlap; the velocity is
// the depth's change over the step). The laboratory's clock runs `lab_time_per_s[k]` lab seconds per
// simulated second in step k (1 when not given).
Cycle press(const MechanismSettings& m, double kv, const std::vector<double>& depth_m, const std::vector<double>& lab_time_per_s = {}) {
  World w;
  const int rock = w.materials.add(material("rock", kv, 0.0, 30.0));
  const int steel = w.materials.add(material("steel", kv, 0.0, 30.0));
  w.materials.set_pair(rock, steel, kv, 0.0, 30.0);
  add_facets(w, square_facets(Vec3::Zero(), Vec3::UnitZ(), 0.2), steel);
  const double a = 0.02;
  const int cube_i = add_rock(w, cube(a, Vec3(0.05, -0.01, 0.0)), rock);  // inside one triangle of the square
  w.contact_model = make_contact_model(m);
  EngineSettings s;
  s.gravity_m_s2.setZero();
  s.damping = 0.0;
  s.dt_s = 1e-6;
  s.blowup_factor = 1e300;  // the cube is moved by hand: its kinetic energy comes from no work
  Simulation sim(std::move(w), s);
  Cycle c;
  const double dt = sim.world().dt_s;
  const double z_centre0 = 0.5 * a;  // the cube's centroid when it just touches
  double previous = 0.0;
  for (size_t k = 0; k < depth_m.size(); ++k) {
    const double d = depth_m[k];
    Body& b = sim.world().bodies[cube_i];
    b.x = Vec3(0.06, 0.0, z_centre0 - d);
    b.v = Vec3(0, 0, -(d - previous) / dt);
    b.L.setZero();
    b.w.setZero();
    sim.world().placements[cube_i].update(b);
    sim.world().lab_time_per_s = k < lab_time_per_s.size() ? lab_time_per_s[k] : 1.0;
    sim.step();
    double f = 0.0;
    for (const Contact& ct : sim.world().contacts)
      if (ct.real) f += std::abs(ct.force_on_b.z());
    c.depth_m.push_back(d);
    c.force_N.push_back(f);
    previous = d;
  }
  c.plastic_J = sim.world().energy.plastic_J;
  for (const Contact& ct : sim.world().contacts) c.stored_at_end_J += ct.state.normal_energy_J;
  return c;
}

// Presses to `depth` in `n` steps and pulls out again in `n`, then three steps apart.
Cycle press_and_release(const MechanismSettings& m, double kv, double depth, int n) {
  std::vector<double> d;
  const double step = depth / n;
  for (int k = 1; k <= 2 * n + 3; ++k) d.push_back(k <= n ? k * step : std::max(0.0, (2 * n - k) * step));
  return press(m, kv, d);
}

// The loop's work, the trapezoid sum of F d(depth) from touching.
double loop_work(const Cycle& c) {
  double w = 0.5 * c.force_N[0] * c.depth_m[0];
  for (size_t k = 1; k < c.depth_m.size(); ++k) w += 0.5 * (c.force_N[k] + c.force_N[k - 1]) * (c.depth_m[k] - c.depth_m[k - 1]);
  return w;
}

MechanismSettings viscoelastic(double tau_s, double beta) {
  MechanismSettings m;
  m.normal_law = "viscoelastic";
  m.set("creep_time_s", tau_s);
  m.set("creep_fraction", beta);
  return m;
}

}  // namespace

TEST_CASE("elastic law: loading and unloading on F = k_v A delta, nothing dissipated", "[sim][mechanisms]") {
  const double kv = 1e11, A = 4e-4;
  const Cycle c = press_and_release(MechanismSettings{}, kv, 2e-4, 100);
  for (size_t k = 0; k < c.depth_m.size(); ++k) CHECK(c.force_N[k] == Approx(kv * A * c.depth_m[k]).margin(1e-6 * kv * A * 2e-4));
  CHECK(c.plastic_J == 0.0);
}

TEST_CASE("elasto-plastic law: unloading stiffness, permanent overlap and dissipated energy equal to the loop area",
          "[sim][mechanisms]") {
  const double kv = 1e11, A = 4e-4, depth = 2e-4, ratio = 4.0;
  MechanismSettings m;
  m.normal_law = "elastoplastic";
  m.set("unloading_stiffness_ratio", ratio);
  const int n = 200;
  const Cycle c = press_and_release(m, kv, depth, n);
  // Loading: F = k_v A delta.
  for (int k = 0; k < n; ++k) CHECK(c.force_N[k] == Approx(kv * A * c.depth_m[k]).epsilon(1e-9));
  const double f_max = kv * A * depth, permanent = depth * (1.0 - 1.0 / ratio);
  CHECK(c.force_N[n - 1] == Approx(f_max).epsilon(1e-9));
  // Unloading: F = k_u A (delta - delta_p), k_u = ratio k_v, zero below the permanent overlap delta_p.
  int unloaded = 0;
  for (size_t k = n; k < c.depth_m.size(); ++k) {
    const double expect = std::max(0.0, ratio * kv * A * (c.depth_m[k] - permanent));
    CHECK(c.force_N[k] == Approx(expect).margin(1e-9 * f_max));
    if (c.depth_m[k] > permanent) ++unloaded;
  }
  CHECK(unloaded > 10);
  // The slope of the unloading branch is ratio x that of the loading branch.
  const double slope_load = (c.force_N[n - 1] - c.force_N[n / 2]) / (c.depth_m[n - 1] - c.depth_m[n / 2]);
  const double slope_unload = (c.force_N[n] - c.force_N[n + 10]) / (c.depth_m[n] - c.depth_m[n + 10]);
  CHECK(slope_unload / slope_load == Approx(ratio).epsilon(1e-6));
  // Loop area: the triangle under the loading line minus the one under the unloading line.
  const double loop = loop_work(c);
  const double exact = 0.5 * f_max * depth * (1.0 - 1.0 / ratio);
  CHECK(loop == Approx(exact).epsilon(0.02));
  CHECK(c.plastic_J == Approx(exact).epsilon(0.02));
  CHECK(c.plastic_J == Approx(loop).epsilon(0.02));
  CHECK(c.stored_at_end_J == 0.0);  // separated: nothing left stored
}

TEST_CASE("elasto-plastic law with ratio 1 is the elastic law", "[sim][mechanisms]") {
  MechanismSettings m;
  m.normal_law = "elastoplastic";
  m.set("unloading_stiffness_ratio", 1.0);
  const Cycle ep = press_and_release(m, 1e11, 2e-4, 50), el = press_and_release(MechanismSettings{}, 1e11, 2e-4, 50);
  CHECK(ep.force_N == el.force_N);
  // Only the energy of the last step before separation is lost (stored in the last real step, it
  // cannot be integrated back to zero): 1/n^2 of the peak's.
  const double peak_stored = 0.5 * 1e11 * 4e-4 * 2e-4 * 2e-4;
  CHECK(ep.plastic_J <= peak_stored / (50.0 * 50.0) * 1.0001);
}

TEST_CASE("the time step sees the stiffest branch of the normal law", "[sim][mechanisms]") {
  World w;
  w.materials.add(material("rock", 1e10, 1e5, 30.0));
  add_rock(w, cube(0.02));
  EngineSettings s;
  s.gravity_m_s2.setZero();
  const double elastic = Simulation(World(w), s).a_priori_dt();
  MechanismSettings m;
  m.normal_law = "elastoplastic";
  m.set("unloading_stiffness_ratio", 9.0);
  w.contact_model = make_contact_model(m);
  const double plastic = Simulation(World(w), s).a_priori_dt();
  // 2 sqrt(m / (9 k_v A + k_s)) against 2 sqrt(m / (k_v A + k_s)): about a third (k_s is small).
  CHECK(plastic / elastic == Approx(1.0 / 3.0).epsilon(0.01));
}

TEST_CASE("viscoelastic law: a held contact relaxes from k_v to (1 - beta) k_v with tau on the laboratory's clock",
          "[sim][mechanisms][viscoelastic]") {
  const double kv = 1e11, A = 4e-4, depth = 2e-4, tau = 1.0, beta = 0.4;
  const int n = 20, hold = 300;
  // Pressed in 20 steps on a clock of 1 lab second per simulated second (20 us: nothing creeps), then
  // held for 300 steps at 1e4 lab seconds per simulated second: 0.01 s of the laboratory's per step.
  std::vector<double> d, clock;
  for (int k = 1; k <= n; ++k) d.push_back(depth * k / n), clock.push_back(1.0);
  for (int k = 0; k < hold; ++k) d.push_back(depth), clock.push_back(1e4);
  const Cycle c = press(viscoelastic(tau, beta), kv, d, clock);
  const double f0 = kv * A * depth;
  CHECK(c.force_N[n - 1] == Approx(f0).epsilon(1e-4));  // loaded at k_v: the dashpot had no time
  const double h = 1e-6 * 1e4 / tau;
  for (int j = 1; j <= hold; ++j) {
    const double t = j * 1e-6 * 1e4;  // lab seconds held
    const double implicit = f0 * ((1 - beta) + beta * std::pow(1.0 + h, -j));  // backward Euler, exactly
    const double exact = f0 * ((1 - beta) + beta * std::exp(-t / tau));
    CHECK(c.force_N[n - 1 + j] == Approx(implicit).epsilon(1e-4));
    CHECK(c.force_N[n - 1 + j] == Approx(exact).epsilon(0.01));
  }
  // After 3 tau the force is within 5 % of beta of the relaxed (1 - beta) k_v A delta.
  CHECK(c.force_N.back() < f0 * ((1 - beta) + 0.06 * beta));
  CHECK(c.force_N.back() > f0 * (1 - beta));
  // What the contact lost while held is dissipated: k_v A delta^2 / 2 (1 - (1 - beta) ...): the stored
  // energy k_v / (2A) ((1 - beta) V^2 + (beta V - V_c)^2 / beta) falls from F0 delta / 2 towards
  // (1 - beta) F0 delta / 2.
  const double lost = 0.5 * f0 * depth - 0.5 * f0 * depth * ((1 - beta) + beta * std::pow(1.0 + h, -2.0 * hold));
  CHECK(c.plastic_J == Approx(lost).epsilon(0.01));
  CHECK(c.stored_at_end_J + c.plastic_J == Approx(0.5 * f0 * depth).epsilon(0.01));
}

TEST_CASE("viscoelastic law: stable for any step, the fully relaxed force at once when dt_lab >> tau",
          "[sim][mechanisms][viscoelastic]") {
  const double kv = 1e11, A = 4e-4, depth = 2e-4, beta = 0.7;
  std::vector<double> d, clock;
  for (int k = 1; k <= 10; ++k) d.push_back(depth * k / 10), clock.push_back(1e12);  // 1e6 lab s per step, tau 1 s
  for (int k = 0; k < 10; ++k) d.push_back(depth), clock.push_back(1e12);
  const Cycle c = press(viscoelastic(1.0, beta), kv, d, clock);
  for (size_t k = 0; k < c.force_N.size(); ++k) {
    CHECK(c.force_N[k] == Approx((1 - beta) * kv * A * c.depth_m[k]).epsilon(1e-5));  // the relaxed stiffness, no overshoot
  }
}

TEST_CASE("viscoelastic law at a constant rate: F = k_v A ((1 - beta) delta + beta r tau (1 - exp(-t / tau))), and faster is stiffer",
          "[sim][mechanisms][viscoelastic]") {
  const double kv = 1e11, A = 4e-4, depth = 2e-4, tau = 10.0, beta = 0.5;
  const int n = 400;
  auto load = [&](double lab_per_s) {
    std::vector<double> d, clock;
    for (int k = 1; k <= n; ++k) d.push_back(depth * k / n), clock.push_back(lab_per_s);
    return press(viscoelastic(tau, beta), kv, d, clock);
  };
  for (double lab_per_s : {1e4, 1e5, 1e6}) {  // loading lasts 0.4, 4 and 40 tau
    const Cycle c = load(lab_per_s);
    const double t_end = n * 1e-6 * lab_per_s, rate = depth / t_end;  // lab seconds, m per lab second
    const double exact = kv * A * ((1 - beta) * depth + beta * rate * tau * (1 - std::exp(-t_end / tau)));
    CAPTURE(lab_per_s, t_end);
    CHECK(c.force_N.back() == Approx(exact).epsilon(0.01));
  }
  // The same depth reached ten times slower (in the laboratory's time) takes less force.
  CHECK(load(1e5).force_N.back() < 0.8 * load(1e4).force_N.back());
}

TEST_CASE("viscoelastic law: a load-hold-unload cycle dissipates its loop area, and beta 0 is the elastic law",
          "[sim][mechanisms][viscoelastic]") {
  const double kv = 1e11, depth = 2e-4;
  std::vector<double> d, clock;
  const int n = 200;
  for (int k = 1; k <= n; ++k) d.push_back(depth * k / n), clock.push_back(5e4);
  for (int k = 0; k < 100; ++k) d.push_back(depth), clock.push_back(5e4);
  for (int k = n - 1; k >= -3; --k) d.push_back(std::max(0, k) * depth / n), clock.push_back(5e4);
  const Cycle c = press(viscoelastic(1.0, 0.5), kv, d, clock);
  // Unloading: the creep volume left the contact slack before the cube is out (a permanent flattening).
  int slack = 0;
  for (size_t k = n + 100; k < c.force_N.size(); ++k)
    if (c.depth_m[k] > 0.0 && c.force_N[k] == 0.0) ++slack;
  CHECK(slack > 5);
  const double loop = loop_work(c);
  CHECK(loop > 0.05 * 0.5 * kv * 4e-4 * depth * depth);
  CHECK(c.stored_at_end_J == 0.0);  // separated
  CHECK(c.plastic_J == Approx(loop).epsilon(0.02));
  // beta = 0: the elastic law, force for force, nothing dissipated.
  const Cycle off = press(viscoelastic(1.0, 0.0), kv, d, clock), el = press(MechanismSettings{}, kv, d, clock);
  CHECK(off.force_N == el.force_N);
  CHECK(off.plastic_J == 0.0);
}
