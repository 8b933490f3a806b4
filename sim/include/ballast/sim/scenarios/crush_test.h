// The single-rock crush test (seed Fig. 6): one rock on a fixed base, loaded by a plate moving down at
// constant velocity to a set displacement or force, optionally held at that force (a servo keeps
// the plate force constant), then unloaded until the plate loses contact.
//
// Outputs in the directory: force_displacement.csv (displacement_m, force_N, phase, time_s,
// fragments), events.csv (one row per break), summary.json (every setting and default, peak force,
// breaks, wall time), force_displacement.svg (the curve with the breaks marked, by gnuplot), and
// vtk/ (bodies.pvd series). Displacement is the plate's travel from first touching the rock's top;
// force is what the rock exerts on the plate, compression positive, N.
#pragma once
#include <nlohmann/json.hpp>
#include <string>

#include "ballast/sim/crushing.h"

namespace ballast::sim {

struct CrushTestSettings {
  double plate_speed_m_s = 0.05;
  double max_displacement_m = 0.0;    // load until this travel (0: 60 % of the rock's height) ...
  double max_force_N = 0.0;           // ... or this force (0: unused); the first reached ends loading
  double hold_s = 0.0;                // then hold the force reached for this long (servo)
  double damping = 0.8;               // quasi-static crushing (physics.md)
  double dt_safety = 0.5;
  double settle_s = 0.01;             // the rock settles on the base under gravity first
  // Stiff enough that the overlap at the breaking load stays a few per mille of the rock's volume
  // (the elastic energy set free by a break, and so the fragments' speed, scales with 1/k_v).
  Material rock{"rock", 2700.0, 1e12, 2e6, 30.96, true};
  Material steel{"steel", 7850.0, 1e12, 2e6, 30.96, false};
  CrushSettings crush;
  int record_every = 10;  // steps between curve rows
  int vtk_every = 0;      // 0: frames at the start, at each break and at the end only
  bool vtk = true;
  bool plot = true;
};

void validate(const CrushTestSettings& s);
nlohmann::json to_json(const CrushTestSettings& s);

// Runs the test on `rock` (placed as given, then moved so that it rests on the base at z = 0).
// Returns the summary (also written to out_dir/summary.json).
nlohmann::json run_crush_test(const ConvexPolyhedron& rock, const CrushTestSettings& s, const std::string& out_dir);

}  // namespace ballast::sim
