// The single-rock crush test (seed Fig. 6): one rock on a fixed base, loaded by a plate through a
// press program (plate controller) at constant speed to a travel or a force, optionally held at that
// force (servo), then unloaded until the plate has left it. Travel is the plate's from first touching
// the settled rock's top; force is what the rock exerts on the plate, compression positive, N. The
// result is returned in memory; the command line's output layer writes its files.
#pragma once
#include <nlohmann/json.hpp>
#include <string>

#include "ballast/sim/config/schema.h"
#include "ballast/sim/material.h"
#include "ballast/sim/mechanisms/catalogue.h"
#include "ballast/sim/scenarios/load_test.h"

namespace ballast::sim {

struct CrushTestSettings {
  double plate_speed_m_s = 0.05;
  double max_displacement_m = 0.0;    // load until this travel (0: 60 % of the rock's height) ...
  double max_force_N = 0.0;           // ... or this force (0: unused); the first reached ends loading
  double hold_s = 0.0;                // then hold the force reached for this long (servo)
  double damping = 0.8;               // quasi-static crushing (physics.md)
  double dt_safety = 0.5;
  double settle_s = 0.01;             // the rock settles on the base under gravity first
  double frame_stiffness_N_m = 0.0;   // press frame compliance in series with the plate (0: rigid)
  // Stiff enough that the overlap at the breaking load stays a few per mille of the rock's volume
  // (the elastic energy set free by a break, and so the fragments' speed, scales with 1/k_v).
  Material rock{"rock", 2700.0, 1e12, 2e6, 30.96, true};
  Material steel{"steel", 7850.0, 1e12, 2e6, 30.96, false};
  MechanismSettings mechanisms = [] {
    MechanismSettings m;
    m.crushing = true;
    return m;
  }();
  int record_every = 10;  // steps between curve samples (and one right after each break)
};

void validate(const CrushTestSettings& s);
nlohmann::json to_json(const CrushTestSettings& s);
config::Schema crush_test_schema(CrushTestSettings& s);
// Reads the [crush_test] table of a TOML file into `s`.
void read_crush_test_config(const std::string& path, CrushTestSettings& s);

struct CrushTestResult {
  LoadTestResult test;
  double rock_volume_m3 = 0.0, rock_r_eq_m = 0.0, rock_mass_kg = 0.0;
  int rock_faces = 0;
  double rock_strength_uniaxial_Pa = 0.0;  // the strength law's value for the rock under uniaxial compression
  double max_displacement_m = 0.0;         // the travel limit used (the setting, or 60 % of the rock's height)
  int fragments_final = 0;
  double volume_final_m3 = 0.0;
};

// Runs the test on `rock` (placed as given, then moved so that it rests on the base at z = 0).
CrushTestResult run_crush_test(const ConvexPolyhedron& rock, const CrushTestSettings& s, const Observers& observers = {});

}  // namespace ballast::sim
