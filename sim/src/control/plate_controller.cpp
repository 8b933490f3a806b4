#include "ballast/sim/control/plate_controller.h"

#include <algorithm>
#include <cmath>

#include "ballast/sim/sim_error.h"

namespace ballast::sim {

const char* to_string(Phase p) {
  switch (p) {
    case Phase::load: return "load";
    case Phase::hold: return "hold";
    case Phase::unload: return "unload";
  }
  return "?";
}

ControlProgram ControlProgram::to_peak(double peak_N, double speed, double hold_s, int cycles, double low_fraction,
                                       double unload_speed) {
  using K = ControlSegment::Kind;
  const double back = unload_speed > 0.0 ? unload_speed : speed;
  ControlProgram p;
  p.segments.push_back({K::load_to, speed, peak_N, 0.0, 0.0});
  if (hold_s > 0.0) p.segments.push_back({K::hold, speed, peak_N, 0.0, hold_s});
  for (int c = 0; c < cycles; ++c) {
    p.segments.push_back({K::unload_to, back, low_fraction * peak_N, 0.0, 0.0});
    p.segments.push_back({K::load_to, speed, peak_N, 0.0, 0.0});
  }
  p.segments.push_back({K::unload_to, back, 0.0, 0.0, 0.0});
  return p;
}

void ControlProgram::validate() const {
  if (segments.empty()) throw InputError("plate program: no segments");
  for (const ControlSegment& s : segments) {
    if (!(s.speed_m_s > 0.0 && std::isfinite(s.speed_m_s))) throw InputError("plate program: expected a positive plate speed in m/s");
    if (s.kind == ControlSegment::Kind::load_to && !(s.force_N > 0.0) && !(s.max_travel_m > 0.0))
      throw InputError("plate program: a loading segment needs a force or a travel to end at");
    if (s.kind == ControlSegment::Kind::hold && !(s.force_N > 0.0 && s.duration_s > 0.0))
      throw InputError("plate program: a hold needs a positive force and duration");
    if (!(s.force_N >= 0.0 && std::isfinite(s.force_N))) throw InputError("plate program: expected non-negative forces in N");
  }
  if (!(frame_stiffness_N_m >= 0.0 && std::isfinite(frame_stiffness_N_m)))
    throw InputError("frame_stiffness_N_m: expected a non-negative stiffness in N/m (0: rigid frame)");
  if (!(release_speed_factor >= 1.0)) throw InputError("plate program: release speed factor must be at least 1");
  if (!(lab_speed_m_s >= 0.0 && std::isfinite(lab_speed_m_s)))
    throw InputError("lab_speed_m_s: expected a non-negative crosshead speed in m/s (0: none)");
}

PlateController::PlateController(ControlProgram program) : program_(std::move(program)) { program_.validate(); }

PlateController PlateController::with_program(ControlProgram program) const {
  program.validate();
  if (current_ >= program.segments.size()) throw std::logic_error("with_program: the other program is shorter");
  for (std::size_t i = 0; i <= current_ && i < program_.segments.size(); ++i)
    if (program.segments[i].kind != program_.segments[i].kind) throw std::logic_error("with_program: segments differ in kind");
  PlateController c = *this;
  c.program_ = std::move(program);
  return c;
}

bool PlateController::segment_done(const ControlSegment& s, double travel, double force, double time) const {
  switch (s.kind) {
    case ControlSegment::Kind::load_to:
      return (s.force_N > 0.0 && force >= s.force_N) || (s.max_travel_m > 0.0 && travel >= s.max_travel_m);
    case ControlSegment::Kind::hold: return time >= segment_end_s_;
    case ControlSegment::Kind::unload_to: return force <= s.force_N && travel < max_travel_m_;
  }
  return true;
}

void PlateController::start_segment(double time) {
  if (current_ < program_.segments.size() && program_.segments[current_].kind == ControlSegment::Kind::hold)
    segment_end_s_ = time + program_.segments[current_].duration_s;
}

// Downwards positive. A hold is a servo on the force that closes at most at the segment's speed.
double PlateController::crosshead_velocity(const ControlSegment& s, double force) const {
  switch (s.kind) {
    case ControlSegment::Kind::load_to: return s.speed_m_s;
    case ControlSegment::Kind::hold: return s.speed_m_s * std::clamp(4.0 * ((s.force_N - force) / s.force_N), -1.0, 1.0);
    case ControlSegment::Kind::unload_to: return -s.speed_m_s;
  }
  return 0.0;
}

bool PlateController::update(Body& plate, double travel, double force, double time, double dt, double stiffness) {
  if (!started_) {
    started_ = true;
    crosshead_m_ = crosshead_m(travel, force);
    start_segment(time);
  }
  max_travel_m_ = std::max(max_travel_m_, travel);
  auto advance = [&] {
    while (current_ < program_.segments.size() && segment_done(program_.segments[current_], travel, force, time)) {
      ++current_;
      start_segment(time);
    }
  };
  if (!program_.switch_after_step) {
    advance();
    if (finished()) return false;
  } else if (finished()) {
    return false;
  }
  const ControlSegment& s = program_.segments[current_];
  const double v = crosshead_velocity(s, force);
  const double k = program_.frame_stiffness_N_m;
  if (k > 0.0) {
    crosshead_m_ += v * dt;
    const double delta = (k * (crosshead_m_ - travel) - force) / (k + 2.0 * std::max(stiffness, 0.0));
    const double cap = program_.release_speed_factor * s.speed_m_s * dt;
    plate.v = Vec3(0, 0, -std::clamp(delta, -cap, cap) / dt);
  } else {
    plate.v = Vec3(0, 0, -v);
  }
  if (program_.switch_after_step) {
    advance();  // this step keeps the motion chosen above; an ended program stops before it
    if (finished()) return false;
  }
  return true;
}

}  // namespace ballast::sim
