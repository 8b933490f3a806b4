// Stage 1 of the Voronoi generator: nuclei in a periodic cube with a minimum distance between them.
//
// The cube has unit number density (side = count^(1/3)), so the mean spacing n^(-1/3) is 1 and the
// minimum distance equals the hard-core ratio. Points are placed by random sequential addition
// (uniform candidates, rejected if closer than the minimum distance to an accepted point, with
// periodic distances), checked against a uniform grid: O(count) expected, not O(count^2).
// Ratio 0 gives a binomial (Poisson with fixed count) process: Poisson–Voronoi cells.
#pragma once
#include <vector>

#include "ballast/shape/random_shapes.h"

namespace ballast::generate {

// Random sequential addition jams at a sphere packing fraction of about 0.38, i.e. a ratio of about
// 0.9; above this bound the sampler would slow down sharply before jamming.
inline constexpr double kMaxHardCoreRatio = 0.85;

struct Nuclei {
  std::vector<Vec3> points;   // in [0, side)^3, dimensionless (mean spacing 1)
  double side = 0.0;          // edge length of the periodic cube
  double min_distance = 0.0;  // = hard-core ratio
};

// Errors (GeometryError): count < 1, ratio outside [0, kMaxHardCoreRatio], or too many rejected
// candidates (more than 2000 per point on average: the ratio is too close to jamming).
Nuclei sample_hard_core_nuclei(Rng& rng, int count, double hard_core_ratio);

}  // namespace ballast::generate
