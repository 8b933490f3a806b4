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

LoadTestResult run_load_test(Simulation& sim, std::int64_t plate_id, PlateController& ctl,
                             const std::vector<BreakEvent>* events, const LoadTestOptions& o, const Observers& observers,
                             const std::string& target_text) {
  const auto t0 = std::chrono::steady_clock::now();
  int plate = -1;
  auto plate_body = [&]() -> Body& {
    auto& bodies = sim.world().bodies;
    if (plate < 0 || plate >= static_cast<int>(bodies.size()) || bodies[plate].id != plate_id) {
      plate = -1;
      for (int i = 0; i < static_cast<int>(bodies.size()); ++i)
        if (bodies[i].id == plate_id) plate = i;
      if (plate < 0) throw RunError("loading: the plate (body " + std::to_string(plate_id) + ") is gone");
    }
    return bodies[plate];
  };
  LoadTestResult r;
  const double z0 = plate_body().x.z();
  for (RunObserver* ob : observers) ob->moment(sim, "start");
  auto record = [&](const CurveSample& s) {
    r.curve.push_back(s);
    bool stop = false;
    for (RunObserver* ob : observers) {
      ob->sample(sim, s);
      stop = ob->stop(s) || stop;
    }
    return stop;
  };
  const auto n_events = [&] { return events ? events->size() : std::size_t{0}; };
  double stiffness = 0.0, d_prev = 0.0, f_prev = 0.0;
  for (std::int64_t k = 0;; ++k) {
    if (o.max_steps > 0 && k > o.max_steps)
      throw RunError("loading: did not finish within " + std::to_string(o.max_steps) + " steps");
    Body& P = plate_body();
    const double d = z0 - P.x.z(), f = P.force.z();
    const Phase before = ctl.phase();
    if (k > 0) (before == Phase::unload ? r.unloading_work_J : r.loading_work_J) += 0.5 * (f + f_prev) * (d - d_prev);
    d_prev = d;
    f_prev = f;
    r.peak_force_N = std::max(r.peak_force_N, f);
    r.max_plate_m = std::max(r.max_plate_m, d);
    r.max_crosshead_m = std::max(r.max_crosshead_m, ctl.crosshead_m(d, f));
    const World& w = sim.world();
    if (!ctl.update(P, d, f, w.time_s, w.dt_s, stiffness)) {
      r.final_plate_m = d;
      r.final_crosshead_m = ctl.crosshead_m(d, f);
      break;
    }
    if (ctl.phase() == Phase::load && P.x.z() < o.min_plate_z_m) {
      std::ostringstream m;
      m.precision(4);
      m << target_text << " cannot be reached before the plate meets the base (reached " << r.peak_force_N / 1000.0
        << " kN at " << 1e3 * d << " mm)";
      throw InputError(m.str());
    }
    if (before == Phase::load && ctl.phase() != Phase::load)
      for (RunObserver* ob : observers) ob->moment(sim, "peak");
    if (k % o.record_every == 0 &&
        record({w.time_s, d, ctl.crosshead_m(d, f), f, ctl.phase(), static_cast<int>(n_events())})) {
      r.stopped = true;
      break;
    }
    const std::size_t seen = n_events();
    sim.step();
    // The frame spring needs the sample's stiffness on the plate: patches are measured on check steps.
    if (ctl.program().frame_stiffness_N_m > 0.0 && sim.estimate_areas) {
      plate_body();  // refreshes the index
      stiffness = contact_stiffness_N_m(sim.world(), plate);
    }
    for (RunObserver* ob : observers) ob->step(sim);
    if (n_events() > seen) {
      const Body& Q = plate_body();
      const double d_after = z0 - Q.x.z();
      for (std::size_t e = seen; e < n_events(); ++e) {
        BreakRecord b{(*events)[e], d_after, ctl.crosshead_m(d_after, f), f};
        r.breaks.push_back(b);
        for (RunObserver* ob : observers) ob->broke(sim, b);
      }
      if (o.sample_after_breaks &&
          record({sim.world().time_s, d_after, ctl.crosshead_m(d_after, f), f, ctl.phase(), static_cast<int>(n_events())})) {
        r.stopped = true;
        break;
      }
    }
  }
  for (RunObserver* ob : observers) ob->moment(sim, "end");
  r.steps = sim.world().step;
  r.dt_s = sim.world().dt_s;
  r.notices = sim.notices();
  r.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return r;
}

}  // namespace ballast::sim
