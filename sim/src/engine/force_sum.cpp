// "reset forces" and "sum forces": each body sums its contacts in the fixed order of its contact
// list, so the result is the same bit for bit whatever the number of threads.
#include "ballast/sim/stages.h"

namespace ballast::sim {
namespace {

class ResetForces final : public Stage {
 public:
  const char* name() const override { return "reset forces"; }
  void run(Simulation& sim) override {
    for (Body& b : sim.world().bodies) {
      b.force.setZero();
      b.torque.setZero();
    }
  }
};

class ForceSum final : public Stage {
 public:
  const char* name() const override { return "sum forces"; }
  void run(Simulation& sim) override {
    World& w = sim.world();
    const Vec3 g = sim.settings().gravity_m_s2;
    const int n = static_cast<int>(w.bodies.size());
    const bool listed = static_cast<int>(w.contact_start.size()) == n + 1;
    const bool torques = w.contact_model.rolling != nullptr;  // contacts carry pure torques too
#pragma omp parallel for schedule(static) if (n > 512)
    for (int i = 0; i < n; ++i) {
      Body& b = w.bodies[i];
      Vec3 f = Vec3::Zero(), t = Vec3::Zero();
      if (listed)
        for (int r = w.contact_start[i]; r < w.contact_start[i + 1]; ++r) {
          const Contact& c = w.contacts[w.contact_refs[r] >> 1];
          if (!c.real) continue;
          const Vec3 fi = (w.contact_refs[r] & 1) ? c.force_on_b : Vec3(-c.force_on_b);
          f += fi;
          t += (c.point - b.x).cross(fi);
          if (torques) t += (w.contact_refs[r] & 1) ? c.torque_on_b : Vec3(-c.torque_on_b);
        }
      if (b.dynamic()) f += b.mass_kg * g;
      b.force += f;
      b.torque += t;
    }
  }
};

}  // namespace

std::unique_ptr<Stage> make_reset_forces() { return std::make_unique<ResetForces>(); }
std::unique_ptr<Stage> make_force_sum() { return std::make_unique<ForceSum>(); }

}  // namespace ballast::sim
