// The two files every loading writes, in one layout for the Hummel test and the crush test:
//   force_displacement.csv  time_s, plate_displacement_m, crosshead_displacement_m, force_N, phase
//                           (load | hold | unload), breaks (so far)
//   events.csv              one row per break: time_s, step, plate and crosshead displacement and force
//                           after the step in which it broke, parent, fragments (ids), fragment volumes,
//                           parent volume and r_eq, von Mises stress, strength, principal stresses
// Units SI; displacement downwards from the plate's start; force on the plate, compression positive.
// And a sieve analysis before and after (psd.csv: sieve_mm, passing_before_percent, passing_after_percent).
#pragma once
#include <string>

#include "ballast/sim/scenarios/load_test.h"
#include "ballast/sim/scenarios/psd.h"

namespace ballast::output {

void write_curve_csv(const std::string& path, const sim::LoadTestResult& r);
void write_events_csv(const std::string& path, const sim::LoadTestResult& r);
void write_psd_csv(const std::string& path, const sim::Psd& before, const sim::Psd& after);

}  // namespace ballast::output
