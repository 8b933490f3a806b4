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

// Presses a 20 mm cube into a floor facet to `depth` and pulls it out again, `n` steps each way, by
// setting its position and velocity before every step (so the law sees exactly that overlap).
Cycle press_and_release(const MechanismSettings& m, double kv, double depth, int n) {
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
  const double dt = sim.world().dt_s, step = depth / n;
  const double z_centre0 = 0.5 * a;  // the cube's centroid when it just touches
  for (int k = 1; k <= 2 * n + 3; ++k) {
    const double d = k <= n ? k * step : std::max(0.0, (2 * n - k) * step);
    const double v = k <= n ? -step / dt : (d > 0.0 || k == 2 * n ? step / dt : 0.0);
    Body& b = sim.world().bodies[cube_i];
    b.x = Vec3(0.06, 0.0, z_centre0 - d);
    b.v = Vec3(0, 0, v);
    b.L.setZero();
    b.w.setZero();
    sim.world().placements[cube_i].update(b);
    sim.step();
    double f = 0.0;
    for (const Contact& ct : sim.world().contacts)
      if (ct.real) f += std::abs(ct.force_on_b.z());
    c.depth_m.push_back(d);
    c.force_N.push_back(f);
  }
  c.plastic_J = sim.world().energy.plastic_J;
  for (const Contact& ct : sim.world().contacts) c.stored_at_end_J += ct.state.normal_energy_J;
  return c;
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
  double loop = 0.5 * c.force_N[0] * c.depth_m[0];  // from touching to the first step
  for (size_t k = 1; k < c.depth_m.size(); ++k)
    loop += 0.5 * (c.force_N[k] + c.force_N[k - 1]) * (c.depth_m[k] - c.depth_m[k - 1]);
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
