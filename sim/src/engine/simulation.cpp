#include <omp.h>

#include <algorithm>
#include <cmath>
#include <sstream>

#include "ballast/sim/engine.h"
#include "ballast/sim/sim_error.h"
#include "ballast/sim/stages.h"

namespace ballast::sim {

const ParallelLoopInfo& parallel_loop_info(ParallelLoop loop) {
  static const ParallelLoopInfo info[kParallelLoops] = {
      {"contact law", "candidate contact pairs", kParallelAboveContacts},
      {"sum forces", "bodies", kParallelAboveBodies},
      {"integrate", "bodies", kParallelAboveBodies},
      {"crushing", "bodies", kParallelAboveBodies}};
  return info[static_cast<int>(loop)];
}

int ThreadUse::most() const { return *std::max_element(largest_team.begin(), largest_team.end()); }

void Simulation::note_team(ParallelLoop loop) {
  int& t = thread_use_.largest_team[static_cast<int>(loop)];
  t = std::max(t, omp_get_num_threads());
}

Simulation::Simulation(World world, EngineSettings settings) : world_(std::move(world)), settings_(settings) {
  if (!(settings_.damping >= 0.0 && settings_.damping < 1.0))
    throw InputError("damping: expected a Cundall damping factor from 0 to below 1");
  if (!(settings_.dt_safety > 0.0 && settings_.dt_safety <= 1.0))
    throw InputError("dt_safety: expected a fraction of the critical step in (0, 1]");
  if (!(settings_.verlet_margin_rel > 0.0 && settings_.verlet_margin_rel <= 2.0))
    throw InputError("verlet_margin: expected a fraction of the smallest r_eq in (0, 2]");
  if (settings_.dt_check_every < 1) throw InputError("dt_check_every: expected a positive number of steps");
  if (!(settings_.dt_grow_margin >= 1.0))
    throw InputError("dt_grow_margin: expected a factor of at least 1 (how far the safe step must exceed the step to grow)");
  if (!settings_.gravity_m_s2.allFinite()) throw InputError("gravity: expected three finite numbers in m/s^2");
  if (!(settings_.inertia_floor >= 0.0 && settings_.inertia_floor <= 1.0))
    throw InputError("inertia_floor: expected a fraction of the starting time step in [0, 1] (0: no inertia scaling)");
  stages_.push_back(make_reset_forces());
  stages_.push_back(make_broad_phase());
  stages_.push_back(make_volumetric_law());
  stages_.push_back(make_force_sum());
  stages_.push_back(make_time_step_check());
  stages_.push_back(make_leapfrog());
  const double crit = a_priori_dt();
  if (world_.dt_s <= 0.0) {  // a restored world keeps its step
    if (settings_.dt_s > 0.0) {
      if (settings_.dt_s > crit) {
        std::ostringstream m;
        m.precision(3);
        m << "dt: " << settings_.dt_s << " s is above the a-priori critical time step " << crit
          << " s (2 sqrt(m / (k_v (4/3) pi r_eq^2 + k_s)) for the lightest rock); use a smaller dt or dt_safety";
        throw InputError(m.str());
      }
      world_.dt_s = settings_.dt_s;
    } else {
      world_.dt_s = std::isfinite(crit) ? settings_.dt_safety * crit : 1e-4;
    }
    world_.dt_floor_s = settings_.inertia_floor * world_.dt_s;
    update_energy();
    world_.energy.initial_total_J = world_.energy.total();
  }
}

Simulation::~Simulation() = default;

void Simulation::insert_before(const std::string& before, std::unique_ptr<Stage> stage) {
  for (auto it = stages_.begin(); it != stages_.end(); ++it)
    if ((*it)->name() == before) {
      stages_.insert(it, std::move(stage));
      return;
    }
  throw std::logic_error("no stage named '" + before + "'");
}

void Simulation::append(std::unique_ptr<Stage> stage) { stages_.push_back(std::move(stage)); }

std::vector<std::string> Simulation::stage_names() const {
  std::vector<std::string> out;
  for (const auto& s : stages_) out.emplace_back(s->name());
  return out;
}

Stage* Simulation::find_stage(const std::string& name) {
  for (const auto& s : stages_)
    if (s->name() == name) return s.get();
  return nullptr;
}

void Simulation::step() {
  // Bodies added to a run with an automatic step (e.g. fill rounds) may need a smaller one.
  if (world_.topology_version != dt_checked_version_) {
    dt_checked_version_ = world_.topology_version;
    raise_inertia_to_floor();
    const double crit = a_priori_dt();
    dt_ceiling_s = settings_.dt_s > 0.0 ? settings_.dt_s : std::isfinite(crit) ? settings_.dt_safety * crit : 1e-4;
    if (settings_.dt_s <= 0.0 && world_.dt_s > dt_ceiling_s) world_.dt_s = dt_ceiling_s;
    // The ledger sees added bodies where they were put, so that the potential energy they release
    // falling counts as available to the blow-up guard from their first step.
    update_energy();
  }
  estimate_areas = world_.step % settings_.dt_check_every == 0 || world_.time_step_check_pending;
  world_.time_step_check_pending = false;
  for (const auto& s : stages_)
    if (world_.step % s->every == 0) s->run(*this);
  world_.time_s += world_.dt_s;
  ++world_.step;
  update_energy();
}

double Simulation::a_priori_dt(const Body& b) const {
  const auto& mats = world_.materials;
  const double factor = world_.contact_model.stiffness_factor();  // the normal law's stiffest branch
  const double r = b.shape->local.r_eq();
  double k = 0.0;
  for (int j = 0; j < mats.size(); ++j)
    k = std::max(k, mats.pair(b.material, j).kv_N_m3 * factor * 4.0 / 3.0 * M_PI * r * r + mats.pair(b.material, j).ks_N_m);
  return 2.0 * std::sqrt(b.inertial_mass_kg() / k);
}

double Simulation::a_priori_dt() const {
  double dt = std::numeric_limits<double>::infinity();
  for (const Body& b : world_.bodies)
    if (b.dynamic()) dt = std::min(dt, a_priori_dt(b));
  return dt;
}

void Simulation::raise_inertia_to_floor() {
  if (!(world_.dt_floor_s > 0.0)) return;
  const double safe = world_.dt_floor_s / settings_.dt_safety;  // the critical step the floor needs
  for (int i = 0; i < static_cast<int>(world_.bodies.size()); ++i) {
    const Body& b = world_.bodies[i];
    if (!b.dynamic()) continue;
    const double crit = a_priori_dt(b);
    if (crit < safe) world_.raise_critical_step(i, crit, safe);
  }
}

int Simulation::real_contacts() const {
  return static_cast<int>(
      std::count_if(world_.contacts.begin(), world_.contacts.end(), [](const Contact& c) { return c.real; }));
}

void Simulation::update_energy() {
  auto& e = world_.energy;
  e.kinetic_J = e.potential_J = e.normal_elastic_J = e.shear_elastic_J = 0.0;
  const Vec3 g = settings_.gravity_m_s2;
  for (const Body& b : world_.bodies) {
    if (!b.dynamic()) continue;
    e.kinetic_J += 0.5 * b.inertial_mass_kg() * b.v.squaredNorm() + 0.5 * b.L.dot(b.w);
    e.potential_J -= b.mass_kg * g.dot(b.x);
  }
  e.potential_max_J = std::max(e.potential_max_J, e.potential_J);
  e.rolling_elastic_J = 0.0;
  const ContactModel& model = world_.contact_model;
  for (const Contact& c : world_.contacts) {
    if (!c.real) continue;
    e.normal_elastic_J += c.state.normal_energy_J;
    const double ks = world_.materials.pair(world_.bodies[c.a].material, world_.bodies[c.b].material).ks_N_m;
    if (ks > 0.0) e.shear_elastic_J += 0.5 * c.state.shear_N.squaredNorm() / ks;
    if (model.rolling) {
      const double r = rolling_radius(world_.bodies[c.a], world_.bodies[c.b]);
      e.rolling_elastic_J += model.rolling->stored_J(c.state.law_state.data() + model.rolling_slot, r, ks);
    }
  }
}

}  // namespace ballast::sim
