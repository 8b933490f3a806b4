// "time-step check": the critical step from the stiffness of the current contacts. A contact of
// cross-section A has the linearised normal stiffness k_n = k_v A (dF/dδ = k_v dV/dδ = k_v A) along
// its normal n and the shear stiffness k_s in its plane. With the partners held still, body i moves in
// six degrees of freedom u = (dx, dθ); a contact at lever r = c − x stretches by g·u along a unit
// direction d, with g = (d, r × d). A patch also resists tilting (the overlap's centroid moves): a
// tilt θ deepens it by θ·(ρ × n) at in-plane offset ρ, so its torque stiffness is k_n [n]× S [n]×ᵀ,
// S the patch's second moment per area (contact.h). So the body's stiffness is
// K = Σ k_n g_n g_nᵀ + k_s Σ_t g_t g_tᵀ + the tilt terms, its mass matrix M = diag(m, m, m, I), and its
// fastest mode has ω² = λ_max(M⁻¹ K), translation and rotation coupled: dt_c = 2 / ω (leap-frog is
// unstable above it). Separate bounds for translation (2 √(m/Σk)) and rotation (2 √(I_min / Σ k |r|²))
// are not exact: for a sliver the second pairs the small moment about its long axis with levers that
// act about the other axes, and gave steps five to ten times too small after breaks. Both partners
// moving can raise ω by up to √2: the default dt_safety 0.5 covers that.
// With a floor (EngineSettings::inertia_floor), a body whose 2 / ω is below floor / dt_safety has its
// inertia raised until it is not: ω² scales as 1 / inertia, so the factor is (floor_crit / dt_c)².
#include <Eigen/Eigenvalues>
#include <cmath>
#include <cstdio>
#include <sstream>

#include "ballast/sim/sim_error.h"
#include "ballast/sim/stages.h"

namespace ballast::sim {
namespace {

Mat3 skew(const Vec3& v) {
  Mat3 m;
  m << 0.0, -v.z(), v.y(), v.z(), 0.0, -v.x(), -v.y(), v.x(), 0.0;
  return m;
}

using Vec6 = Eigen::Matrix<double, 6, 1>;
using Mat6 = Eigen::Matrix<double, 6, 6>;

// 2 / ω_max of body i against its real contacts (partners held still); infinite without contacts.
double body_critical_step(const World& w, int i) {
  const Body& b = w.bodies[i];
  // Body frame: the mass matrix is diagonal there; D = M^(-1/2).
  const Mat3 Rt = b.rotation().transpose();
  Vec6 D;
  D.head<3>().setConstant(1.0 / std::sqrt(b.inertial_mass_kg()));
  const Vec3 I = b.inertial_moments_kg_m2();
  for (int k = 0; k < 3; ++k) D[3 + k] = 1.0 / std::sqrt(I[k]);
  Mat6 A = Mat6::Zero();  // D K D
  bool any = false;
  const ContactModel& model = w.contact_model;
  const double stiffness_factor = model.stiffness_factor();  // the normal law's stiffest branch
  auto add = [&](double k, const Vec3& r, const Vec3& d) {
    Vec6 g;
    g << d, r.cross(d);
    g = g.cwiseProduct(D);
    A.selfadjointView<Eigen::Lower>().rankUpdate(g, k);
  };
  for (int ref = w.contact_start[i]; ref < w.contact_start[i + 1]; ++ref) {
    const Contact& c = w.contacts[w.contact_refs[ref] >> 1];
    if (!c.real) continue;
    const ContactPatch& patch = w.contact_patches[w.contact_refs[ref] >> 1];
    const PairLaw& law = w.materials.pair(w.bodies[c.a].material, w.bodies[c.b].material);
    const Vec3 r = Rt * (c.point - b.x), n = Rt * c.state.normal;
    const Vec3 t1 = n.unitOrthogonal(), t2 = n.cross(t1);
    const double kn = law.kv_N_m3 * stiffness_factor * patch.area_m2;
    add(kn, r, n);
    add(law.ks_N_m, r, t1);
    add(law.ks_N_m, r, t2);
    // Tilting the patch by θ deepens it by θ·(ρ × n) at ρ: torque stiffness k_n [n]× S [n]×ᵀ.
    const Mat3 N = skew(n), S = Rt * patch.second_moment_m2 * Rt.transpose();
    const Mat3 Kt = kn * N * S * N.transpose();
    for (int p = 0; p < 3; ++p)
      for (int q = 0; q <= p; ++q) A(3 + p, 3 + q) += D[3 + p] * D[3 + q] * Kt(p, q);
    if (model.rolling) {  // rolling resistance: k_r about the tangent axes
      const double r = rolling_radius(w.bodies[c.a], w.bodies[c.b]);
      const Mat3 Kr = model.rolling->stiffness_Nm(r, law.ks_N_m) * (Mat3::Identity() - n * n.transpose());
      for (int p = 0; p < 3; ++p)
        for (int q = 0; q <= p; ++q) A(3 + p, 3 + q) += D[3 + p] * D[3 + q] * Kr(p, q);
    }
    any = true;
  }
  if (!any) return std::numeric_limits<double>::infinity();
  const Eigen::SelfAdjointEigenSolver<Mat6> eig(A, Eigen::EigenvaluesOnly);
  const double omega2 = eig.eigenvalues()[5];
  return omega2 > 0.0 ? 2.0 / std::sqrt(omega2) : std::numeric_limits<double>::infinity();
}

class TimeStepCheck final : public Stage {
 public:
  const char* name() const override { return "time-step check"; }
  void run(Simulation& sim) override {
    if (!sim.estimate_areas) return;  // the contact law only measured areas on check steps
    World& w = sim.world();
    double dt_c = std::numeric_limits<double>::infinity();
    std::int64_t worst = -1;
    const int n = static_cast<int>(w.bodies.size());
    const double safety = sim.settings().dt_safety;
    const double floor_crit = w.dt_floor_s / safety;  // the critical step the floor needs (0: no floor)
    // Bodies added or replaced since the contact law ran (a break this step): measure next step.
    if (static_cast<int>(w.contact_start.size()) != n + 1 || w.contact_patches.size() != w.contacts.size()) return;
    for (int i = 0; i < n; ++i) {
      const Body& b = w.bodies[i];
      if (!b.dynamic()) continue;
      double d = body_critical_step(w, i);
      if (d < floor_crit) {  // inertia scaling
        w.raise_critical_step(i, d, floor_crit);
        d = floor_crit;
      }
      if (d < dt_c) {
        dt_c = d;
        worst = b.id;
      }
    }
    sim.contact_dt_s = dt_c;
    if (!(w.dt_s > dt_c)) {
      // Grow an adapted step back once the stiff contacts are gone (never above the ceiling).
      const double grown = std::min(safety * dt_c, sim.dt_ceiling_s);
      if (sim.settings().on_unstable == UnstablePolicy::adapt && grown > sim.settings().dt_grow_margin * w.dt_s)
        w.dt_s = grown;
      return;
    }
    std::ostringstream msg;
    msg.precision(3);
    msg << "step " << w.step << ": time step " << w.dt_s << " s exceeds the critical step " << dt_c
        << " s of the current contacts (body " << worst << ")";
    switch (sim.settings().on_unstable) {
      case UnstablePolicy::stop: throw RunError(msg.str() + "; stopping (on_unstable = stop)");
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
