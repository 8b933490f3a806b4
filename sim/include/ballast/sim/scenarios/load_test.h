// Driving a plate through a test program and recording the curve: the loop that the Hummel test and
// the single-rock crush test share. The plate controller (control/plate_controller.h) moves the
// plate; the curve is sampled every `record_every` steps, at the reversal (the peak) and at the end;
// every break is recorded with the plate's travel and force.
#pragma once
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "ballast/sim/scenarios/observer.h"

namespace ballast::sim {

struct LoadTestOptions {
  int record_every = 20;             // steps between curve samples
  bool sample_after_breaks = false;  // also a sample right after each break (the crush test's detail)
  // While loading, the plate's centre may not go below this height (m): the target cannot be reached.
  double min_plate_z_m = -std::numeric_limits<double>::infinity();
  std::int64_t max_steps = 0;        // 0: no limit; else a RunError beyond it
};

struct LoadTestResult {
  std::vector<CurveSample> curve;
  std::vector<BreakRecord> breaks;
  double peak_force_N = 0.0;
  double max_plate_m = 0.0, max_crosshead_m = 0.0;
  double final_plate_m = 0.0, final_crosshead_m = 0.0;  // where the program ended (the permanent set)
  double loading_work_J = 0.0, unloading_work_J = 0.0;  // ∫ F d(plate travel) while loading or holding / unloading
  std::int64_t steps = 0;  // the world's step count at the end
  double dt_s = 0.0;       // the time step at the end
  double dt_floor_s = 0.0; // the inertia-scaling floor of the step (0: none; EngineSettings::inertia_floor)
  // Inertia scaling at the end: bodies with a raised inertia, the inertia they were given beyond their
  // mass (sum of (scale - 1) m), the largest scale, and the kinetic energy the raising removed.
  int inertia_scaled_bodies = 0;
  double inertia_added_kg = 0.0, inertia_scale_max = 1.0, inertia_scaling_J = 0.0;
  double wall_s = 0.0;
  std::vector<std::string> notices;
  bool stopped = false;    // an observer ended it early
};

// Runs `sim` with the plate (body id `plate_id`, driven) under `controller` until the program ends.
// `events` is the crushing stage's event list (may be null without crushing). Throws InputError when
// the plate goes below options.min_plate_z_m while loading (the target is out of reach; the message
// names `target_text`), RunError past max_steps or when the simulation fails.
LoadTestResult run_load_test(Simulation& sim, std::int64_t plate_id, PlateController& controller,
                             const std::vector<BreakEvent>* events, const LoadTestOptions& options,
                             const Observers& observers, const std::string& target_text = "the target");

// The same loop one iteration at a time, so that a loading can be forked: a copy of its state bound
// to a copy of the simulation continues exactly as the original would (the Hummel test's lower peaks
// branch off the loading to the highest one, hummel.h's run_hummel_shared).
class LoadTest {
 public:
  LoadTest(Simulation& sim, std::int64_t plate_id, PlateController controller, const std::vector<BreakEvent>* events,
           LoadTestOptions options, Observers observers, std::string target_text);
  // This loading's state (curve so far, controller, counters) bound to another simulation `sim`
  // holding a copy of the original's world, with its own crushing events `events` (a copy too) and
  // `controller` (the original's state with another program, PlateController::with_program).
  LoadTest(const LoadTest& original, Simulation& sim, PlateController controller, const std::vector<BreakEvent>* events,
           Observers observers);
  // The plate's travel and force the next iteration starts from.
  double travel_m() const;
  double force_N() const;
  const PlateController& controller() const { return ctl_; }
  // One iteration: record, let the controller decide, step. False once the program has ended (or an
  // observer stopped it); then result() is complete.
  bool iterate();
  const LoadTestResult& result() const { return r_; }
  LoadTestResult take_result();

 private:
  Body& plate();
  Simulation* sim_;
  std::int64_t plate_id_;
  int plate_index_ = -1;
  PlateController ctl_;
  const std::vector<BreakEvent>* events_;
  LoadTestOptions o_;
  Observers observers_;
  std::string target_;
  LoadTestResult r_;
  double z0_ = 0.0, stiffness_ = 0.0, d_prev_ = 0.0, f_prev_ = 0.0, wall_s_ = 0.0;
  double lab_time_s_ = 0.0;  // the laboratory's clock since the start (CurveSample::lab_time_s)
  std::int64_t k_ = 0;
  bool done_ = false;
  std::size_t events_seen_ = 0;
};

// The normal stiffness of the body's current contacts, Σ k_v A (N/m), from the last time-step check's
// contact patches (0 when none were measured).
double contact_stiffness_N_m(const World& w, int body);

}  // namespace ballast::sim
