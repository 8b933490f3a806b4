// What a calibration compares between a recording and a simulated curve: the travel of the press at
// given fractions of the peak force, measured from the seating point.
//
// Seating point: the first point of the loading branch where the force reaches seating_fraction x
// the peak (interpolated): the free travel before the sample carries load depends on how the top of
// a pack lies, not on its material, so every travel is measured from there.
//   load_q      travel from seating to where the loading branch first reaches q x peak (q < 1)
//   max         the largest travel (where the press reverses)
//   recovery_q  the recovery from the largest travel to where the unloading branch first falls to
//               q x peak (elastic: it does not carry the scatter of how far the pack compacted)
//   unload_q    for the lowest unloading level (5 % by default): travel from seating there, the
//               permanent set (the tail to zero force is the last rocks losing contact, which is
//               ill-conditioned)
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
  std::string name;   // "load_0.3", "max", "recovery_0.5", "unload_0.05", "psd_16"
  std::string phase;  // loading_low, loading_middle, loading_high, peak, unloading, permanent, psd
  double level = 0.0;  // q, or the sieve in mm
};

// The travel where the loading branch first reaches force F, and where the unloading branch first
// falls to F, interpolated between samples (NaN if it never does): the crossings every travel
// feature is made of.
double loading_reach(const std::vector<CurvePoint>& curve, double F);
double unloading_reach(const std::vector<CurvePoint>& curve, double F);

// The features a spec asks for, in order.
std::vector<Feature> feature_list(const FeatureSpec& spec);
// Their values for a curve reaching `peak_N` (m; PSD in %). Throws InputError when the curve lacks a
// part the spec needs (no seating point, an unloading branch that stays above a level).
std::vector<double> curve_features(const std::vector<CurvePoint>& curve, double peak_N, const FeatureSpec& spec,
                                   const std::vector<double>& passing_percent = {});

// The covariance (row-major, n x n, m^2 and %^2) of a recording's features from its sensors' noise: a
// force error sd_F moves a crossing by sd_F / slope (the branch's local slope there), the displacement
// error adds sd_d; the seating point's own shift moves every travel feature alike (a fully correlated
// term); PSD features get psd_sd.
std::vector<double> sensor_covariance(const std::vector<CurvePoint>& curve, double peak_N, const FeatureSpec& spec,
                                      double force_sd_N, double displacement_sd_m, double psd_sd_percent);

std::vector<CurvePoint> curve_points(const Recording& r);
// A simulated curve as a press records it (crosshead travel; holding counts as loading).
std::vector<CurvePoint> curve_points(const LoadTestResult& t);
// Mass passing the given sieves after the test, % (linear between the sieve series' points).
std::vector<double> passing_at(const Psd& psd, const std::vector<double>& sieves_mm);

}  // namespace ballast::sim
