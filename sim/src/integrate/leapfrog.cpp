// "integrate": leap-frog with Cundall's non-viscous damping.
//
// Translation: v(t+dt/2) = v(t-dt/2) + dt F/m, x(t+dt) = x(t) + dt v(t+dt/2).
// Rotation (aspherical bodies): the world angular momentum L advances like v; the orientation
// advances by the exact rotation of angle |ω| dt about ω, where ω is the angular velocity at mid-step
// computed with the orientation predicted to mid-step (the scheme Yade calls exactAsphericalRot, with
// the mid-step orientation used consistently).
// Damping: each component of force and torque is scaled by (1 - λ sign(F_i v_i)), with v the
// velocity predicted to time t (v(t-dt/2) + dt/2 F/m), as Yade does.
#include <algorithm>
#include <cmath>
#include <sstream>

#include "ballast/sim/sim_error.h"
#include "ballast/sim/stages.h"

namespace ballast::sim {
namespace {

Quat turn(const Vec3& w, double dt) {
  const double a = w.norm() * dt;
  if (a < 1e-300) return Quat::Identity();
  return Quat(Eigen::AngleAxisd(a, w / w.norm()));
}

Vec3 damped(const Vec3& f, const Vec3& v, double lambda, double& power) {
  Vec3 out;
  for (int i = 0; i < 3; ++i) {
    const double fv = f(i) * v(i);
    out(i) = f(i) * (1.0 - lambda * (fv > 0.0 ? 1.0 : (fv < 0.0 ? -1.0 : 0.0)));
    power += lambda * std::abs(fv);
  }
  return out;
}

class LeapFrog final : public Stage {
 public:
  const char* name() const override { return "integrate"; }

  void run(Simulation& sim) override {
    World& w = sim.world();
    const double dt = w.dt_s;
    const double lambda = sim.settings().damping;
    const int n = static_cast<int>(w.bodies.size());
    check(sim);
    power_.assign(n, 0.0);
    driven_.assign(n, 0.0);
#pragma omp parallel for schedule(static) if (n > kParallelAboveBodies)
    for (int i = 0; i < n; ++i) {
      if (i == 0) sim.note_team(ParallelLoop::integrate);
      Body& b = w.bodies[i];
      if (b.kind == BodyKind::fixed) continue;
      if (b.kind == BodyKind::driven) {
        // Work done on the rest by this body: minus the force it feels, along its motion.
        driven_[i] = -(b.force.dot(b.v) + b.torque.dot(b.w)) * dt;
        b.x += b.v * dt;
        b.q = (turn(b.w, dt) * b.q).normalized();
        w.placements[i].update(b);
        continue;
      }
      double power = 0.0;
      const double m = b.inertial_mass_kg();
      const Vec3 I = b.inertial_moments_kg_m2();
      const Vec3 f = damped(b.force, b.v + 0.5 * dt / m * b.force, lambda, power);
      b.v += dt / m * f;
      b.x += dt * b.v;

      // Angular velocity predicted to time t for damping: from L(t) = L(t-dt/2) + dt/2 T.
      const Mat3 R = b.rotation();
      const Vec3 Lt = b.L + 0.5 * dt * b.torque;
      const Vec3 wt = R * (R.transpose() * Lt).cwiseQuotient(I);
      const Vec3 t = damped(b.torque, wt, lambda, power);
      const Vec3 Lt_damped = b.L + 0.5 * dt * t;
      const Vec3 w_now = R * (R.transpose() * Lt_damped).cwiseQuotient(I);
      const Quat q_half = (turn(w_now, 0.5 * dt) * b.q).normalized();
      b.L += dt * t;
      const Mat3 Rh = q_half.toRotationMatrix();
      b.w = Rh * (Rh.transpose() * b.L).cwiseQuotient(I);
      b.q = (turn(b.w, dt) * b.q).normalized();
      power_[i] = power * dt;
      w.placements[i].update(b);
    }
    double damped_J = 0.0, driven_J = 0.0;
    for (int i = 0; i < n; ++i) {  // fixed order
      damped_J += power_[i];
      driven_J += driven_[i];
    }
    w.energy.damping_J += damped_J;
    w.energy.driven_work_J += driven_J;
  }

 private:
  // Before anything moves: NaN forces and runaway kinetic energy stop the run with the state intact.
  static void check(Simulation& sim) {
    const World& w = sim.world();
    for (const Body& b : w.bodies) {
      if (!b.dynamic()) continue;
      if (!(b.force.allFinite() && b.torque.allFinite() && b.x.allFinite() && b.v.allFinite())) {
        std::ostringstream m;
        m << "step " << w.step << ": non-finite force or state on body " << b.id;
        throw RunError(m.str());
      }
    }
    const auto& e = w.energy;
    for (double x : {e.kinetic_J, e.potential_J, e.normal_elastic_J, e.shear_elastic_J, e.rolling_elastic_J,
                     e.damping_J, e.friction_J, e.plastic_J, e.driven_work_J, e.removed_J, e.placed_J, e.inertia_scaling_J})
      if (!std::isfinite(x)) {
        std::ostringstream m;
        m << "step " << w.step << ": the energy ledger is not finite (kinetic " << e.kinetic_J
          << " J, gravity potential " << e.potential_J << " J): speeds or forces beyond what a double holds";
        throw RunError(m.str());
      }
    // Drift of the balance, relative to its largest term; below a floor of 1e-9 J per kg (as the
    // blow-up guard) the terms are round-off and their ratio means nothing.
    const double bound = sim.settings().max_energy_residual;
    const double drift = e.total() - e.initial_total_J;
    if (bound > 0.0 && w.step > 0 && std::abs(drift) > 1e-9 * std::max(1.0, w.dynamic_mass_kg())) {
      // The residual's scale (drift / residual, its largest term), and the terms it leaves out
      // (overlaps placed at the start among them).
      const double scale = std::max({std::abs(drift / e.residual()), std::abs(e.placed_J), std::abs(e.shear_elastic_J),
                                     std::abs(e.rolling_elastic_J), std::abs(e.removed_J)});
      if (std::abs(drift) > bound * scale) {
        std::ostringstream m;
        m.precision(3);
        m << "step " << w.step << ": the energy balance residual " << drift / scale << " of the largest term (" << scale
          << " J) exceeds max_energy_residual " << bound
          << ": energy was created or lost (a rock through a wall, a time step too large?)";
        throw RunError(m.str());
      }
    }
    // What could have become kinetic energy: the initial energy, the potential released since the
    // highest state seen (bodies added later raise it), work put in, energy stored or set free. The
    // elastic terms count by magnitude: overlaps present at the start store energy the ledger never
    // saw being put in, and releasing it drives the stored terms negative.
    const double available = std::abs(e.initial_total_J) + std::max(0.0, e.potential_max_J - e.potential_J) +
                             std::abs(e.driven_work_J) + std::abs(e.normal_elastic_J) + std::abs(e.shear_elastic_J) +
                             std::abs(e.removed_J) + 1e-9 * std::max(1.0, w.dynamic_mass_kg());
    if (e.kinetic_J > sim.settings().blowup_factor * available) {
      std::ostringstream m;
      m.precision(3);
      m << "step " << w.step << ": kinetic energy " << e.kinetic_J << " J exceeds " << sim.settings().blowup_factor
        << " x the energy put in (" << available << " J): the run is unstable (time step too large?)";
      throw RunError(m.str());
    }
  }

  std::vector<double> power_, driven_;
};

}  // namespace

std::unique_ptr<Stage> make_leapfrog() { return std::make_unique<LeapFrog>(); }

}  // namespace ballast::sim
