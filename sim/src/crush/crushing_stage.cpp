// "crushing": checks every crushable rock's particle stress against its strength and splits the
// ones that fail into four (docs in crushing.h). Runs after "sum forces", before "integrate".
#include <Eigen/Eigenvalues>
#include <cmath>
#include <sstream>

#include "ballast/sim/crushing.h"
#include "ballast/sim/sim_error.h"

namespace ballast::sim {
namespace {

double unit_hash(std::uint64_t seed, std::uint64_t id) {  // splitmix64 -> [0, 1)
  std::uint64_t z = seed * 0x9e3779b97f4a7c15ull + id + 0x632be59bd9b4e019ull;
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
  z ^= z >> 31;
  return static_cast<double>(z >> 11) * 0x1.0p-53;
}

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
#pragma omp parallel for schedule(dynamic, 32) if (n > 512)
    for (int i = 0; i < n; ++i) {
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
  double strength(const Body& b, const Mat3& sigma) const {
    const double r = b.shape->local.r_eq(), V = b.shape->local.volume();
    switch (s_.criterion) {
      case CrushCriterion::seed: return s_.f0_Pa_m / r;
      case CrushCriterion::weibull: {
        const double u = unit_hash(s_.seed, static_cast<std::uint64_t>(b.id));
        return s_.weibull_sigma0_Pa * std::pow(s_.weibull_V0_m3 / V * std::log(1.0 / (1.0 - u)), 1.0 / s_.weibull_m);
      }
      case CrushCriterion::mohr_coulomb: {
        // Expressed as the von Mises stress at which the Mohr–Coulomb condition is reached for this
        // stress state's shape: scale σ by t until (σ_I − σ_III)/2 = c cos φ − (σ_I + σ_III)/2 sin φ.
        Eigen::SelfAdjointEigenSolver<Mat3> eig(sigma, Eigen::EigenvaluesOnly);
        const double s1 = eig.eigenvalues()(2), s3 = eig.eigenvalues()(0);
        const double phi = s_.mc_phi_deg * M_PI / 180.0, c = s_.mc_c0_Pa_m / r;
        const double load = 0.5 * (s1 - s3) + 0.5 * (s1 + s3) * std::sin(phi);
        if (!(load > 0.0)) return std::numeric_limits<double>::infinity();
        return von_mises(sigma) * c * std::cos(phi) / load;
      }
    }
    return std::numeric_limits<double>::infinity();
  }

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
    const Vec3 omega = Rp * (Rp.transpose() * parent.L).cwiseQuotient(parent.inertia_kg_m2);
    for (size_t k = 0; k < pieces.size(); ++k) {
      Body f = make_body(pieces[k], parent.material, BodyKind::dynamic, density);
      f.v = parent.v + omega.cross(f.x - parent.x);
      f.w = omega;
      const Mat3 R = f.rotation();
      f.L = R * f.inertia_kg_m2.cwiseProduct(R.transpose() * f.w);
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

const char* to_string(CrushCriterion c) {
  switch (c) {
    case CrushCriterion::seed: return "seed";
    case CrushCriterion::weibull: return "weibull";
    case CrushCriterion::mohr_coulomb: return "mohr-coulomb";
  }
  return "?";
}

void validate(const CrushSettings& s) {
  if (!(s.f0_Pa_m > 0.0)) throw SimError("crushing f0: expected a positive strength constant in Pa·m");
  if (!(s.min_r_eq_m >= 0.0)) throw SimError("crushing min_r_eq: expected a non-negative length in m");
  if (s.every < 1) throw SimError("crushing every: expected a positive number of steps");
  if (!(s.weibull_sigma0_Pa > 0.0 && s.weibull_V0_m3 > 0.0 && s.weibull_m > 0.0))
    throw SimError("crushing weibull: sigma0, V0 and m must be positive");
  if (!(s.mc_c0_Pa_m > 0.0 && s.mc_phi_deg >= 0.0 && s.mc_phi_deg < 90.0))
    throw SimError("crushing mohr-coulomb: c0 > 0 and 0 <= phi < 90 degrees expected");
}

std::unique_ptr<Stage> make_crushing(const CrushSettings& s, std::vector<BreakEvent>* events) {
  validate(s);
  return std::make_unique<Crushing>(s, events);
}

}  // namespace ballast::sim
