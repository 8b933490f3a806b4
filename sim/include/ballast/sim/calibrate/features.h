// What a calibration compares between a recording and a simulated curve: the travel of the press at
// given fractions of the peak force, measured from the seating point.
//
// Seating point: the first point of the loading branch where the force reaches seating_fraction x
// the peak (interpolated): the free travel before the sample carries load depends on how the top of
// a pack lies, not on its material, so every travel is measured from there.
//   load_q      travel from seating to where the loading branch first reaches q x peak (q < 1)
//   max         the largest travel (where the press reverses)
//   unload_q    travel from seating where the unloading branch first falls to q x peak; the lowest
//               level (5 % by default) stands for the permanent set (the tail to zero force is the
//               last rocks losing contact, which is ill-conditioned)
//   psd_<mm>    % passing a sieve after the test (when the recording has a sieve analysis)
// Travel is the press's (the crosshead's; equal to the plate's with a rigid frame), in metres.
#pragma once
#include <string>
#include <vector>

#include "ballast/sim/calibrate/recording.h"
#include "ballast/sim/scenarios/load_test.h"
#include "ballast/sim/scenarios/psd.h"

namespace ballast::sim {

struct FeatureSpec {
  double seating_fraction = 0.02;
  std::vector<double> load_levels = {0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9};
  std::vector<double> unload_levels = {0.75, 0.5, 0.25, 0.1, 0.05};
  std::vector<double> sieves_mm;  // empty: no PSD features
};

struct CurvePoint {
  double travel_m = 0.0, force_N = 0.0;
  bool unloading = false;
};

struct Feature {
  std::string name;   // "load_0.3", "max", "unload_0.05", "psd_16"
  std::string phase;  // loading_low, loading_middle, loading_high, peak, unloading, permanent, psd
  double level = 0.0;  // q, or the sieve in mm
};

// The features a spec asks for, in order.
std::vector<Feature> feature_list(const FeatureSpec& spec);
// Their values for a curve reaching `peak_N` (m; PSD in %). Throws InputError when the curve lacks a
// part the spec needs (no seating point, an unloading branch that stays above a level).
std::vector<double> curve_features(const std::vector<CurvePoint>& curve, double peak_N, const FeatureSpec& spec,
                                   const std::vector<double>& passing_percent = {});

std::vector<CurvePoint> curve_points(const Recording& r);
// A simulated curve as a press records it (crosshead travel; holding counts as loading).
std::vector<CurvePoint> curve_points(const LoadTestResult& t);
// Mass passing the given sieves after the test, % (linear between the sieve series' points).
std::vector<double> passing_at(const Psd& psd, const std::vector<double>& sieves_mm);

}  // namespace ballast::sim
