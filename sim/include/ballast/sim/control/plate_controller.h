// The loading plate's controller: a program of segments that a press runs (load at constant speed to
// a force or a travel, hold a force, unload to a force), driving the plate through the frame.
//
// Sign conventions: travel is positive downwards (into the sample), from where the plate started;
// force is what the sample pushes on the plate, compression positive (N).
//
// The frame: with frame_stiffness_N_m = 0 the frame is rigid and the plate moves at the segment's
// speed. Otherwise a spring k_frame sits between the crosshead, which the program drives, and the
// plate (frame, load cell and platen compliance of a real press): the crosshead advances at the
// segment's speed and the plate moves to keep F = k_frame (crosshead − plate) (massless spring,
// solved each step with the sample's current contact stiffness K as
// δ_plate = (k_frame (x_crosshead − x_plate) − F) / (k_frame + K_est), K_est ≥ K / 2 keeping it stable).
// The recorded crosshead travel is plate travel + F / k_frame, as a press's displacement transducer
// reads it. When the force drops (a break) the spring releases; the plate then moves at most
// release_speed_factor × the segment's speed.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "ballast/sim/body.h"

namespace ballast::sim {

enum class Phase : std::uint8_t { load = 0, hold = 1, unload = 2 };
const char* to_string(Phase p);

struct ControlSegment {
  enum class Kind : std::uint8_t { load_to, hold, unload_to };
  Kind kind = Kind::load_to;
  double speed_m_s = 0.0;       // crosshead speed (> 0)
  double force_N = 0.0;         // load_to: ends at F >= it (0: no force target); hold: the force held;
                                // unload_to: ends at F <= it once the plate has come back
  double max_travel_m = 0.0;    // load_to: also ends at this plate travel (0: none)
  double duration_s = 0.0;      // hold: how long
  Phase phase() const { return kind == Kind::load_to ? Phase::load : kind == Kind::hold ? Phase::hold : Phase::unload; }
};

struct ControlProgram {
  std::vector<ControlSegment> segments;
  // When a segment's end is reached: false (the Hummel test) switches before the step, so that step
  // already moves for the next segment; true (the crush test) lets that step move as before.
  bool switch_after_step = false;
  double frame_stiffness_N_m = 0.0;  // 0: rigid frame
  double release_speed_factor = 5.0;
  // The laboratory's crosshead speed this test stands for (m/s; 0: none). A segment at speed v then
  // lasts v / lab_speed_m_s laboratory seconds per simulated second: the clock of rate-dependent laws.
  double lab_speed_m_s = 0.0;

  // Load to `peak` at `speed`, optionally hold it for `hold_s`, run `cycles` unload–reload cycles
  // between low_fraction × peak and the peak, then unload to zero; unloading at `unload_speed`
  // (0: the loading speed).
  static ControlProgram to_peak(double peak_N, double speed_m_s, double hold_s = 0.0, int cycles = 0,
                                double low_fraction = 0.1, double unload_speed_m_s = 0.0);
  void validate() const;  // InputError for an impossible program
};

class PlateController {
 public:
  explicit PlateController(ControlProgram program);
  // Sets the plate's velocity for the coming step from its travel and force (of the last step) and
  // the clock; `stiffness_N_m` is the sample's current contact stiffness on the plate (for the frame
  // spring; ignored with a rigid frame). Returns false once the program has ended (the velocity is
  // then left as it was).
  bool update(Body& plate, double travel_m, double force_N, double time_s, double dt_s, double stiffness_N_m);
  Phase phase() const { return program_.segments[std::min(current_, program_.segments.size() - 1)].phase(); }
  std::size_t segment() const { return current_; }
  bool finished() const { return current_ >= program_.segments.size(); }
  // What a press's transducer reads for this plate travel and force.
  double crosshead_m(double travel_m, double force_N) const {
    return program_.frame_stiffness_N_m > 0.0 ? travel_m + force_N / program_.frame_stiffness_N_m : travel_m;
  }
  const ControlProgram& program() const { return program_; }
  // Laboratory seconds per simulated second in the current segment (its speed over the laboratory's;
  // a hold keeps its loading speed's ratio); 1 without a laboratory speed.
  double lab_time_per_s() const {
    if (!(program_.lab_speed_m_s > 0.0)) return 1.0;
    return program_.segments[std::min(current_, program_.segments.size() - 1)].speed_m_s / program_.lab_speed_m_s;
  }
  // This controller's state (segment, clock, crosshead, deepest travel) running another program whose
  // segments up to the current one have the same kinds (a lower peak of the same test).
  PlateController with_program(ControlProgram program) const;

 private:
  bool segment_done(const ControlSegment& s, double travel_m, double force_N, double time_s) const;
  void start_segment(double time_s);
  double crosshead_velocity(const ControlSegment& s, double force_N) const;

  ControlProgram program_;
  std::size_t current_ = 0;
  double segment_end_s_ = 0.0;  // hold: when it ends
  double max_travel_m_ = -1e300;
  double crosshead_m_ = 0.0;    // the commanded crosshead travel (compliant frame)
  bool started_ = false;
};

}  // namespace ballast::sim
