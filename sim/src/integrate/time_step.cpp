// "time-step check": the critical step from the stiffness of the current contacts. A contact of
// cross-section A has the linearised normal stiffness k_v A (dF/dδ = k_v dV/dδ = k_v A) and the
// shear stiffness k_s; k = k_v A + k_s bounds its stiffness in any direction. For a body,
// translation: dt_c = 2 sqrt(m / Σk); rotation about its weakest axis: 2 sqrt(I_min / Σ (k_v A |r × n|² + k_s r²)),
// r the lever of each contact point about the centroid. Leap-frog is unstable above dt_c.
#include <cmath>
#include <cstdio>
#include <sstream>

#include "ballast/sim/sim_error.h"
#include "ballast/sim/stages.h"

namespace ballast::sim {
namespace {

class TimeStepCheck final : public Stage {
 public:
  const char* name() const override { return "time-step check"; }
  void run(Simulation& sim) override {
    if (!sim.estimate_areas) return;  // the contact law only measured areas on check steps
    World& w = sim.world();
    double dt_c = std::numeric_limits<double>::infinity();
    std::int64_t worst = -1;
    const int n = static_cast<int>(w.bodies.size());
    for (int i = 0; i < n; ++i) {
      const Body& b = w.bodies[i];
      if (!b.dynamic() || static_cast<int>(w.contact_start.size()) != n + 1) continue;
      double k = 0.0, kr = 0.0;
      for (int ref = w.contact_start[i]; ref < w.contact_start[i + 1]; ++ref) {
        const Contact& c = w.contacts[w.contact_refs[ref] >> 1];
        if (!c.real) continue;
        const PairLaw& law = w.materials.pair(w.bodies[c.a].material, w.bodies[c.b].material);
        const double kn = law.kv_N_m3 * c.area_m2;
        const Vec3 r = c.point - b.x;
        k += kn + law.ks_N_m;
        kr += kn * r.cross(c.state.normal).squaredNorm() + law.ks_N_m * r.squaredNorm();
      }
      double d = std::numeric_limits<double>::infinity();
      if (k > 0.0) d = std::min(d, 2.0 * std::sqrt(b.mass_kg / k));
      if (kr > 0.0) d = std::min(d, 2.0 * std::sqrt(b.inertia_kg_m2.minCoeff() / kr));
      if (d < dt_c) {
        dt_c = d;
        worst = b.id;
      }
    }
    sim.contact_dt_s = dt_c;
    const double safety = sim.settings().dt_safety;
    if (!(w.dt_s > dt_c)) return;
    std::ostringstream msg;
    msg.precision(3);
    msg << "step " << w.step << ": time step " << w.dt_s << " s exceeds the critical step " << dt_c
        << " s of the current contacts (body " << worst << ")";
    switch (sim.settings().on_unstable) {
      case UnstablePolicy::stop: throw SimError(msg.str() + "; stopping (on_unstable = stop)");
      case UnstablePolicy::warn:
        if (sim.notices().size() < 100) sim.notices().push_back(msg.str());
        break;
      case UnstablePolicy::adapt:
        w.dt_s = safety * dt_c;
        msg << "; time step reduced to " << w.dt_s << " s";
        if (sim.notices().size() < 100) sim.notices().push_back(msg.str());
        break;
    }
  }
};

}  // namespace

std::unique_ptr<Stage> make_time_step_check() { return std::make_unique<TimeStepCheck>(); }

}  // namespace ballast::sim
