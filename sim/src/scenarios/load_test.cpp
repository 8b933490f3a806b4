// The loading loop shared by the Hummel test and the crush test (load_test.h).
#include "ballast/sim/scenarios/load_test.h"

#include <algorithm>
#include <chrono>
#include <sstream>

#include "ballast/sim/sim_error.h"

namespace ballast::sim {

double contact_stiffness_N_m(const World& w, int body) {
  if (static_cast<int>(w.contact_start.size()) != static_cast<int>(w.bodies.size()) + 1 ||
      w.contact_patches.size() != w.contacts.size())
    return 0.0;
  const double factor = w.contact_model.stiffness_factor();
  double k = 0.0;
  for (int r = w.contact_start[body]; r < w.contact_start[body + 1]; ++r) {
    const int ci = w.contact_refs[r] >> 1;
    const Contact& c = w.contacts[ci];
    if (!c.real) continue;
    k += w.materials.pair(w.bodies[c.a].material, w.bodies[c.b].material).kv_N_m3 * factor * w.contact_patches[ci].area_m2;
  }
  return k;
}

LoadTest::LoadTest(Simulation& sim, std::int64_t plate_id, PlateController controller, const std::vector<BreakEvent>* events,
                   LoadTestOptions options, Observers observers, std::string target_text)
    : sim_(&sim), plate_id_(plate_id), ctl_(std::move(controller)), events_(events), o_(options), observers_(std::move(observers)),
      target_(std::move(target_text)) {
  z0_ = plate().x.z();
  events_seen_ = events_ ? events_->size() : 0;
  for (RunObserver* ob : observers_) ob->moment(*sim_, "start");
}

LoadTest::LoadTest(const LoadTest& original, Simulation& sim, PlateController controller, const std::vector<BreakEvent>* events,
                   Observers observers)
    : LoadTest(original) {
  sim_ = &sim;
  ctl_ = std::move(controller);
  events_ = events;
  observers_ = std::move(observers);
  plate_index_ = -1;
}

Body& LoadTest::plate() {
  auto& bodies = sim_->world().bodies;
  if (plate_index_ < 0 || plate_index_ >= static_cast<int>(bodies.size()) || bodies[plate_index_].id != plate_id_) {
    plate_index_ = -1;
    for (int i = 0; i < static_cast<int>(bodies.size()); ++i)
      if (bodies[i].id == plate_id_) plate_index_ = i;
    if (plate_index_ < 0) throw RunError("loading: the plate (body " + std::to_string(plate_id_) + ") is gone");
  }
  return bodies[plate_index_];
}

double LoadTest::travel_m() const {
  for (const Body& b : sim_->world().bodies)
    if (b.id == plate_id_) return z0_ - b.x.z();
  return 0.0;
}

double LoadTest::force_N() const {
  for (const Body& b : sim_->world().bodies)
    if (b.id == plate_id_) return b.force.z();
  return 0.0;
}

bool LoadTest::iterate() {
  if (done_) return false;
  const auto t0 = std::chrono::steady_clock::now();
  Simulation& sim = *sim_;
  const auto n_events = [&] { return events_ ? events_->size() : std::size_t{0}; };
  auto record = [&](CurveSample s) {
    s.lab_time_s = lab_time_s_;
    r_.curve.push_back(s);
    bool stop = false;
    for (RunObserver* ob : observers_) {
      ob->sample(sim, s);
      stop = ob->stop(s) || stop;
    }
    return stop;
  };
  auto finish = [&](bool stopped) {
    done_ = true;
    r_.stopped = stopped;
    for (RunObserver* ob : observers_) ob->moment(sim, "end");
    r_.steps = sim.world().step;
    r_.dt_s = sim.world().dt_s;
    r_.dt_floor_s = sim.world().dt_floor_s;
    r_.inertia_scaled_bodies = 0;
    r_.inertia_added_kg = 0.0;
    r_.inertia_scale_max = 1.0;
    for (const Body& b : sim.world().bodies) {
      if (!b.dynamic() || b.inertia_scale == 1.0) continue;
      ++r_.inertia_scaled_bodies;
      r_.inertia_added_kg += (b.inertia_scale - 1.0) * b.mass_kg;
      r_.inertia_scale_max = std::max(r_.inertia_scale_max, b.inertia_scale);
    }
    r_.inertia_scaling_J = sim.world().energy.inertia_scaling_J;
    r_.notices = sim.notices();
    wall_s_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    r_.wall_s = wall_s_;
    return false;
  };
  if (o_.max_steps > 0 && k_ > o_.max_steps)
    throw RunError("loading: did not finish within " + std::to_string(o_.max_steps) + " steps");
  Body& P = plate();
  const double d = z0_ - P.x.z(), f = P.force.z();
  const Phase before = ctl_.phase();
  if (k_ > 0) (before == Phase::unload ? r_.unloading_work_J : r_.loading_work_J) += 0.5 * (f + f_prev_) * (d - d_prev_);
  d_prev_ = d;
  f_prev_ = f;
  r_.peak_force_N = std::max(r_.peak_force_N, f);
  r_.max_plate_m = std::max(r_.max_plate_m, d);
  r_.max_crosshead_m = std::max(r_.max_crosshead_m, ctl_.crosshead_m(d, f));
  const World& w = sim.world();
  if (!ctl_.update(P, d, f, w.time_s, w.dt_s, stiffness_)) {
    r_.final_plate_m = d;
    r_.final_crosshead_m = ctl_.crosshead_m(d, f);
    // The end is always a sample: between two regular samples a steep unloading branch can fall from
    // several % of the peak to zero, and a curve that stops above its last force level has no
    // unloading features.
    record({w.time_s, d, ctl_.crosshead_m(d, f), f, ctl_.phase(), static_cast<int>(n_events())});
    return finish(false);
  }
  if (ctl_.phase() == Phase::load && P.x.z() < o_.min_plate_z_m) {
    std::ostringstream m;
    m.precision(4);
    m << target_ << " cannot be reached before the plate meets the base (reached " << r_.peak_force_N / 1000.0 << " kN at "
      << 1e3 * d << " mm)";
    throw InputError(m.str());
  }
  const bool reversed = before == Phase::load && ctl_.phase() != Phase::load;
  if (reversed)
    for (RunObserver* ob : observers_) ob->moment(sim, "peak");
  // The reversal is always a sample too: the force that reached the target can last fewer steps than
  // record_every (a force chain forming after a break), and a curve without it falls short of its peak.
  if ((reversed || k_ % o_.record_every == 0) &&
      record({w.time_s, d, ctl_.crosshead_m(d, f), f, ctl_.phase(), static_cast<int>(n_events())}))
    return finish(true);
  const std::size_t seen = n_events();
  // Rate-dependent laws run on the laboratory's clock for the segment the controller is in.
  sim.world().lab_time_per_s = ctl_.lab_time_per_s();
  const double t_before = sim.world().time_s;
  sim.step();
  lab_time_s_ += (sim.world().time_s - t_before) * sim.world().lab_time_per_s;
  ++k_;
  // The frame spring needs the sample's stiffness on the plate: patches are measured on check steps.
  if (ctl_.program().frame_stiffness_N_m > 0.0 && sim.estimate_areas) {
    plate();  // refreshes the index
    stiffness_ = contact_stiffness_N_m(sim.world(), plate_index_);
  }
  for (RunObserver* ob : observers_) ob->step(sim);
  if (n_events() > seen) {
    const double d_after = z0_ - plate().x.z();
    for (std::size_t e = seen; e < n_events(); ++e) {
      BreakRecord b{(*events_)[e], d_after, ctl_.crosshead_m(d_after, f), f};
      r_.breaks.push_back(b);
      for (RunObserver* ob : observers_) ob->broke(sim, b);
    }
    if (o_.sample_after_breaks &&
        record({sim.world().time_s, d_after, ctl_.crosshead_m(d_after, f), f, ctl_.phase(), static_cast<int>(n_events())}))
      return finish(true);
  }
  wall_s_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return true;
}

LoadTestResult LoadTest::take_result() { return std::move(r_); }

LoadTestResult run_load_test(Simulation& sim, std::int64_t plate_id, PlateController& controller,
                             const std::vector<BreakEvent>* events, const LoadTestOptions& o, const Observers& observers,
                             const std::string& target_text) {
  LoadTest t(sim, plate_id, controller, events, o, observers, target_text);
  while (t.iterate()) {
  }
  controller = t.controller();
  return t.take_result();
}

}  // namespace ballast::sim
