// "crushing": checks every crushable rock's particle stress against its strength and splits the
// ones that fail into four (docs in crushing.h). Runs after "sum forces", before "integrate".
#include <Eigen/Eigenvalues>
#include <cmath>
#include <sstream>

#include "ballast/sim/crushing.h"
#include "ballast/sim/mechanisms/catalogue.h"
#include "ballast/sim/sim_error.h"

namespace ballast::sim {
namespace {

class Crushing final : public Stage {
 public:
  Crushing(const CrushSettings& s, std::vector<BreakEvent>* events) : s_(s), events_(events) { every = s.every; }
  const char* name() const override { return "crushing"; }

  void run(Simulation& sim) override {
    World& w = sim.world();
    const int n = static_cast<int>(w.bodies.size());
    struct Check {
      bool breaks = false;
      Mat3 sigma;
      double vm = 0.0, strength = 0.0;
    };
    std::vector<Check> checks(n);
#pragma omp parallel for schedule(dynamic, 32) if (n > kParallelAboveBodies)
    for (int i = 0; i < n; ++i) {
      if (i == 0) sim.note_team(ParallelLoop::crushing);
      const Body& b = w.bodies[i];
      if (!b.dynamic() || !w.materials[b.material].crushable) continue;
      const double r = b.shape->local.r_eq();
      if (r < s_.min_r_eq_m) continue;
      Check& c = checks[i];
      c.sigma = particle_stress(w, i);
      c.vm = von_mises(c.sigma);
      c.strength = strength(b, c.sigma);
      c.breaks = c.vm > c.strength;
    }
    for (int i = 0; i < n; ++i)
      if (checks[i].breaks) split(sim, i, checks[i].sigma, checks[i].vm, checks[i].strength);
  }

 private:
  double strength(const Body& b, const Mat3& sigma) const { return s_.strength->strength_Pa(b, sigma); }

  void split(Simulation& sim, int i, const Mat3& sigma, double vm, double strength) {
    World& w = sim.world();
    const Body parent = w.bodies[i];
    const auto pieces = split_in_four(world_polyhedron(parent), parent.x, sigma);
    if (pieces.size() != 4) return;  // a degenerate cut: the rock stays whole this step
    // The parent's contacts end: their stored elastic energy is released by the break.
    double released = 0.0;
    for (int r = w.contact_start[i]; r < w.contact_start[i + 1]; ++r) {
      Contact& c = w.contacts[w.contact_refs[r] >> 1];
      if (c.real) {
        released += c.state.normal_energy_J;
        const double ks = w.materials.pair(w.bodies[c.a].material, w.bodies[c.b].material).ks_N_m;
        if (ks > 0.0) released += 0.5 * c.state.shear_N.squaredNorm() / ks;
        if (const ContactModel& m = w.contact_model; m.rolling)
          released += m.rolling->stored_J(c.state.law_state.data() + m.rolling_slot,
                                          rolling_radius(w.bodies[c.a], w.bodies[c.b]), ks);
      }
      c.real = false;
      c.state = ContactState{};
    }
    w.energy.removed_J += released;
    const double density = w.materials[parent.material].density_kg_m3;
    BreakEvent ev;
    ev.time_s = w.time_s;
    ev.step = w.step;
    ev.parent = parent.id;
    ev.parent_volume_m3 = parent.shape->local.volume();
    ev.parent_r_eq_m = parent.shape->local.r_eq();
    ev.von_mises_Pa = vm;
    ev.strength_Pa = strength;
    Eigen::SelfAdjointEigenSolver<Mat3> eig(sigma, Eigen::EigenvaluesOnly);
    ev.principal_Pa = Vec3(eig.eigenvalues()(2), eig.eigenvalues()(1), eig.eigenvalues()(0));
    const Vec3 g = sim.settings().gravity_m_s2;
    // The parent's angular velocity consistent with its angular momentum and present orientation
    // (leap-frog keeps L and ω half a step apart), so that the pieces' total L is the parent's.
    const Mat3 Rp = parent.rotation();
    const Vec3 omega = Rp * (Rp.transpose() * parent.L).cwiseQuotient(parent.inertial_moments_kg_m2());
    for (size_t k = 0; k < pieces.size(); ++k) {
      Body f = make_body(pieces[k], parent.material, BodyKind::dynamic, density);
      f.v = parent.v + omega.cross(f.x - parent.x);
      f.w = omega;
      f.inertia_scale = parent.inertia_scale;  // pieces keep the parent's scaling: momentum is kept
      const Mat3 R = f.rotation();
      f.L = R * f.inertial_moments_kg_m2().cwiseProduct(R.transpose() * f.w);
      f.parent = parent.id;
      f.generation = parent.generation + 1;
      f.force = f.mass_kg * g;
      f.torque.setZero();
      int index = i;
      if (k == 0)
        w.replace(i, std::move(f));
      else
        index = w.add(std::move(f));
      ev.fragments.push_back(w.bodies[index].id);
      ev.fragment_volumes_m3.push_back(pieces[k].volume());
    }
    if (events_) events_->push_back(std::move(ev));
    sim.request_time_step_check();
  }

  CrushSettings s_;
  std::vector<BreakEvent>* events_;
};

}  // namespace

void validate(const CrushSettings& s) {
  if (!(s.min_r_eq_m >= 0.0)) throw InputError("crushing min_r_eq: expected a non-negative length in m");
  if (s.every < 1) throw InputError("crushing every: expected a positive number of steps");
}

std::unique_ptr<Stage> make_crushing(const CrushSettings& settings, std::vector<BreakEvent>* events) {
  validate(settings);
  CrushSettings s = settings;
  if (!s.strength) s.strength = make_crush_settings(MechanismSettings{}).strength;  // the seed's law
  return std::make_unique<Crushing>(s, events);
}

}  // namespace ballast::sim
