// Rolling resistance: the law's torque against its closed form, and the energy ledger of a pack
// settling with it on.
#include <catch2/catch.hpp>

#include "ballast/sim/mechanisms/catalogue.h"
#include "ballast/sim/mechanisms/rolling_law.h"
#include "sim_fixtures.h"

using namespace ballast;
using namespace ballast::sim;
using namespace ballast::sim::test;

namespace {

ContactModel rolling(double mu, double ratio) {
  MechanismSettings m;
  m.rolling_law = "elastic-plastic";
  m.set("rolling_friction", mu);
  m.set("rolling_stiffness_ratio", ratio);
  return make_contact_model(m);
}

}  // namespace

TEST_CASE("rolling resistance: M = -k_r theta about tangent axes, no twisting torque, capped at mu_r r F_n",
          "[sim][mechanisms][rolling]") {
  const ContactModel model = rolling(0.1, 2.0);
  REQUIRE(model.rolling);
  const double r = 0.01, ks = 1e5, fn = 1000.0, kr = 2.0 * ks * r * r;
  CHECK(model.rolling->stiffness_Nm(r, ks) == Approx(kr));
  double state[3] = {0, 0, 0};
  RollingInput in;
  in.normal = Vec3::UnitZ();
  in.normal_force_N = fn;
  in.radius_m = r;
  in.ks_N_m = ks;
  // Small rolling about x, plus a twist about the normal that must not count.
  in.rotation_rad = Vec3(1e-4, 0.0, 5e-3);
  RollingOutput out = model.rolling->torque(in, state);
  CHECK((out.torque_on_b_Nm - Vec3(-kr * 1e-4, 0.0, 0.0)).norm() < 1e-15);
  CHECK(out.dissipated_J == 0.0);
  CHECK(out.stored_J == Approx(0.5 * kr * 1e-8));
  // It accumulates, and stops at the cap, dissipating the excess.
  in.previous_normal = Vec3::UnitZ();
  in.rotation_rad = Vec3(1.0, 0.0, 0.0);
  out = model.rolling->torque(in, state);
  const double cap = 0.1 * r * fn;
  CHECK(out.torque_on_b_Nm.norm() == Approx(cap).epsilon(1e-12));
  CHECK(out.torque_on_b_Nm.x() < 0.0);
  CHECK(out.dissipated_J == Approx((kr * (1.0 + 1e-4) - cap) * cap / kr).epsilon(1e-9));
}

TEST_CASE("a pack settling with rolling resistance keeps its energy balance and carries its weight", "[sim][mechanisms][rolling]") {
  // The fixture's rocks start slightly overlapping; the ledger's estimate of that stored energy
  // (k_v V^2 / 2A per contact) is the same with and without rolling resistance, so the residual
  // rolling resistance adds is the difference of the two runs' residuals.
  Simulation plain(box_pack(), settling());
  for (int k = 0; k < 60000 && !(k > 2000 && plain.world().energy.kinetic_J < 1e-12); ++k) plain.step();
  World w = box_pack();
  w.contact_model = rolling(0.05, 1.0);
  Simulation sim(std::move(w), settling());
  for (int k = 0; k < 60000 && !(k > 2000 && sim.world().energy.kinetic_J < 1e-12); ++k) sim.step();
  const auto& e = sim.world().energy;
  INFO("kinetic " << e.kinetic_J << " potential " << e.potential_J << " normal " << e.normal_elastic_J << " shear "
                  << e.shear_elastic_J << " rolling " << e.rolling_elastic_J << " damping " << e.damping_J << " friction "
                  << e.friction_J << " initial " << e.initial_total_J);
  INFO("residual with rolling resistance " << e.residual() << ", without " << plain.world().energy.residual());
  CHECK(std::abs(e.residual() - plain.world().energy.residual()) < 2e-2);
  CHECK(e.rolling_elastic_J > 0.0);
  double weight = 0.0;
  for (const Body& b : sim.world().bodies)
    if (b.dynamic()) weight += b.mass_kg * 9.81;
  CHECK(-wall_force(sim.world()).z() == Approx(weight).epsilon(0.01));
}
