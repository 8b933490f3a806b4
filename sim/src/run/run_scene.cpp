#include "ballast/sim/run/run_scene.h"
#include "ballast/sim/fnv1a.h"

#include <omp.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <sstream>

#include "ballast/sim/sim_error.h"

namespace ballast::sim {
namespace {

using Clock = std::chrono::steady_clock;

bool finished(const Simulation& sim, const EndCondition& end) {
  const World& w = sim.world();
  if (end.steps > 0 && w.step >= end.steps) return true;
  if (end.end_time_s > 0.0 && w.time_s >= end.end_time_s - 1e-12 * end.end_time_s) return true;
  if (end.kinetic_below_J >= 0.0 && w.step >= std::max<std::int64_t>(end.min_steps, 1) &&
      w.energy.kinetic_J < end.kinetic_below_J)
    return true;
  return false;
}

}  // namespace

std::string initial_overlap_report(Simulation& sim, double max_rel) {
  sim.find_stage("detect contacts")->run(sim);
  const World& w = sim.world();
  std::ostringstream out;
  int listed = 0, count = 0;
  Overlap ov;
  for (const Contact& c : w.contacts) {
    const Body &A = w.bodies[c.a], &B = w.bodies[c.b];
    if (!intersect(w.placements[c.a].view(*A.shape), w.placements[c.b].view(*B.shape), ov)) continue;
    const double rel = ov.volume / std::min(A.shape->local.volume(), B.shape->local.volume());
    if (rel <= max_rel) continue;
    ++count;
    if (listed++ < 10) {
      out.precision(3);
      out << (listed > 1 ? "; " : "") << A.id << "-" << B.id << " (" << 100.0 * rel << " %)";
    }
  }
  if (!count) return "";
  std::ostringstream m;
  m.precision(3);
  m << count << " pair(s) of bodies overlap by more than " << 100.0 * max_rel
    << " % of the smaller volume at the start (max_initial_overlap): " << out.str() << (count > 10 ? "; ..." : "");
  return m.str();
}

std::string scene_fingerprint(const Scene& sc) {
  nlohmann::json physics;
  for (const char* k : {"materials", "pairs", "walls", "bodies", "mechanisms"})
    if (sc.echo.contains(k)) physics[k] = sc.echo[k];
  std::ostringstream o;
  o << std::hex << fnv1a(physics.dump());
  return o.str();
}

SceneRun run_scene(const Scene& sc, World world, bool restarted, std::int64_t steps, const std::vector<SceneObserver*>& observers) {
  EndCondition end = sc.end;
  if (steps >= 0) end = EndCondition{steps, 0.0, -1.0, 0};
  if (sc.engine.threads > 0) omp_set_num_threads(sc.engine.threads);
  if (restarted && world.dynamic_count() == 0) throw InputError("the checkpoint holds no dynamic bodies");
  Simulation sim(std::move(world), sc.engine);
  if (sc.mechanisms.crushing) sim.insert_before("integrate", make_crushing(make_crush_settings(sc.mechanisms), nullptr));
  if (!restarted) {
    const std::string overlaps = initial_overlap_report(sim, sc.max_initial_overlap);
    if (!overlaps.empty()) throw InputError(sc.path + ": " + overlaps);
  }
  SceneRun run;
  const std::int64_t step0 = sim.world().step;
  const auto t0 = Clock::now();
  for (SceneObserver* o : observers) o->started(sim);
  try {
    while (!finished(sim, end)) {
      sim.step();
      for (SceneObserver* o : observers) o->stepped(sim);
    }
  } catch (const SimError& e) {
    run.problem = e.what();
  }
  run.steps = sim.world().step - step0;
  run.wall_s = std::chrono::duration<double>(Clock::now() - t0).count();
  for (SceneObserver* o : observers) o->ended(sim, run.problem);
  if (!run.problem.empty()) throw RunError(run.problem);
  return run;
}

nlohmann::json scene_summary(const Simulation& sim, const SceneRun& run, std::int64_t step0, double dt0) {
  const World& w = sim.world();
  nlohmann::json s;
  s["status"] = run.problem.empty() ? "finished" : "stopped: " + run.problem;
  s["particles"] = w.dynamic_count();
  s["bodies"] = w.bodies.size();
  s["steps"] = w.step - step0;
  s["step_total"] = w.step;
  s["time_s"] = w.time_s;
  s["wall_s"] = run.wall_s;
  s["steps_per_s"] = run.wall_s > 0 ? static_cast<double>(w.step - step0) / run.wall_s : 0.0;
  // The threads the loops really ran with (a loop below its size threshold runs serially), not only
  // the threads available.
  const ThreadUse& use = sim.thread_use();
  s["threads"] = std::max(1, use.most());
  s["threads_available"] = omp_get_max_threads();
  nlohmann::json loops;
  for (int k = 0; k < kParallelLoops; ++k) {
    const ParallelLoopInfo& info = parallel_loop_info(static_cast<ParallelLoop>(k));
    loops[info.stage] = {
        {"threads", use.largest_team[k]}, {"parallel_above", info.parallel_above}, {"counted", info.counted}};
  }
  s["parallel_loops"] = loops;
  s["real_contacts_final"] = sim.real_contacts();
  s["dt_s"] = {{"initial", dt0},
               {"final", w.dt_s},
               {"a_priori_critical", sim.a_priori_dt()},
               {"contact_critical_last", std::isfinite(sim.contact_dt()) ? nlohmann::json(sim.contact_dt()) : nlohmann::json(nullptr)}};
  const auto& e = w.energy;
  s["energy_J"] = {{"kinetic", e.kinetic_J},
                   {"potential_gravity", e.potential_J},
                   {"normal_elastic", e.normal_elastic_J},
                   {"shear_elastic", e.shear_elastic_J},
                   {"rolling_elastic", e.rolling_elastic_J},
                   {"damping_dissipated", e.damping_J},
                   {"friction_dissipated", e.friction_J},
                   {"plastic_dissipated", e.plastic_J},
                   {"work_by_driven_bodies", e.driven_work_J},
                   {"placed_overlaps", e.placed_J},
                   {"inertia_scaling_removed", e.inertia_scaling_J},
                   {"initial_total", e.initial_total_J},
                   {"balance_residual_relative", e.residual()}};
  s["notices"] = sim.notices();
  return s;
}

}  // namespace ballast::sim
