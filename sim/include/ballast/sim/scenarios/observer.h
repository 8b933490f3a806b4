// Watching a scenario without editing it: progress lines, VTK frames, side views for a report, early
// stops (a calibration ends a run whose curve already misses its target). A scenario calls every
// observer it was given at these points; observers only read the simulation.
#pragma once
#include <string>
#include <vector>

#include "ballast/sim/control/plate_controller.h"
#include "ballast/sim/crushing.h"

namespace ballast::sim {

// One recorded point of a loading curve. Travel is positive downwards from the plate's start; the
// force is the force on the plate computed in the last step (at the positions one step before the
// travel given; 3 µm at the Hummel test's 0.2 m/s), compression positive, N.
struct CurveSample {
  double time_s = 0.0;
  double plate_m = 0.0;      // plate travel
  double crosshead_m = 0.0;  // plate travel + F / k_frame (equal with a rigid frame)
  double force_N = 0.0;
  Phase phase = Phase::load;
  int breaks = 0;  // breaks so far
  // The laboratory's clock (s) since the load test started: simulated time scaled segment by segment
  // by the controller's lab_time_per_s (without a laboratory speed, time_s minus the start's).
  double lab_time_s = 0.0;
};

struct BreakRecord {
  BreakEvent event;
  double plate_m = 0.0, crosshead_m = 0.0;  // after the step in which it broke
  double force_N = 0.0;                     // the force of that step (which broke it)
};

class RunObserver {
 public:
  virtual ~RunObserver() = default;
  // A stage of a scenario begins: "fill round 2", "settle", "load to 30 kN", ...
  virtual void stage(const Simulation&, const std::string& /*name*/) {}
  virtual void sample(const Simulation&, const CurveSample&) {}
  virtual void broke(const Simulation&, const BreakRecord&) {}
  // After every step of a loading.
  virtual void step(const Simulation&) {}
  // A moment of a loading worth a picture: "start", "peak" (the plate reverses), "end".
  virtual void moment(const Simulation&, const std::string& /*what*/) {}
  // Asked after every recorded sample: true ends the loading there (its result says "stopped").
  virtual bool stop(const CurveSample&) { return false; }
};

using Observers = std::vector<RunObserver*>;

}  // namespace ballast::sim
