// Sieve analysis of a sample: mass passing each sieve of a series. A rock's sieve size is the
// intermediate side of its minimal-width box (libshape's sieve_size_m, as the generator uses).
#pragma once
#include <vector>

#include "ballast/sim/world.h"

namespace ballast::sim {

// EN 933-2 sieve series (mm) with the 22/32 grading sieves added.
const std::vector<double>& standard_sieves_mm();

struct Psd {
  std::vector<double> sieve_mm;         // apertures
  std::vector<double> passing_percent;  // mass passing each, % of the sample
  double mass_kg = 0.0;
  int rocks = 0;
};

// The sieve analysis of the world's dynamic bodies.
Psd sieve_analysis(const World& w, const std::vector<double>& sieves_mm = standard_sieves_mm());

}  // namespace ballast::sim
