// Comparing force–travel curves: the loading branch measured from the seating point, forces at given
// travels, RMS differences. The Hummel series, calibration and diagnosis all compare curves this way.
#pragma once
#include <vector>

#include "ballast/sim/scenarios/observer.h"

namespace ballast::sim {

// The loading branch of a curve, travel measured from the seating point: the first sample on the
// loading phase whose force reaches `seating_force_N` (the free travel above a pack of a given height
// then does not count). `crosshead` chooses the travel a press records over the plate's own.
struct Branch {
  std::vector<double> d, f;          // loading samples from the seating point on
  std::vector<double> all_d, all_f;  // the whole curve, same origin (for plots)
  double seat_m = 0.0;               // travel at the seating point
  double range_m = 0.0;              // loading branch length from the seating point
};
// Throws InputError when the loading never reaches the seating force.
Branch loading_branch(const std::vector<CurveSample>& curve, double seating_force_N, bool crosshead = false);

// Force at travel x on a loading branch (travel non-decreasing), linear between samples.
double force_at(const Branch& b, double x);
// RMS of the force difference at `points` travels from 0 to `range_m`.
double rms_difference(const Branch& a, const Branch& b, double range_m, int points);

struct MeanSd {
  double mean = 0.0, sd = 0.0;  // sd with n - 1
};
MeanSd mean_sd(const std::vector<double>& v);

}  // namespace ballast::sim
