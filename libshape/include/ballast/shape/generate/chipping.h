// Stage 4b of the Voronoi generator (optional): corner chipping, the way crushed and handled ballast
// gets its extra faces.
//
// A rock takes K chips, K ~ Poisson(m) with its own mean m = mean_count * (1 + count_spread * (2 w - 1)),
// w ~ U(0, 1): rocks differ in how much handling they have seen (spread 0: K ~ Poisson(mean_count);
// spread 1: m ~ U(0, 2 mean_count), a wider spread of face counts). A chip is a blow from a uniformly random
// direction u: it knocks off the corner that sticks out most along u (the rock's support point in
// direction u) by the plane perpendicular to u at depth h below that point,
// h = U(depth_lo, depth_hi) * r_eq (r_eq of the unchipped rock; h is capped at half the centroid's
// distance to the support plane, so a chip never takes the centre). A corner is thus chipped with a
// probability proportional to the solid angle of its normal cone: sharp corners break first. Chips
// follow one another, each cutting the rock the previous ones left. Chipping a corner where three
// faces meet adds one face and two vertices; a deep chip can take several corners (and faces) at
// once. Mean count 0 turns chipping off and draws nothing, so rocks and their random stream are
// exactly those of the plain generator.
//
// The draws (w and the count by inversion of one uniform each, then three uniforms per chip) come from a small
// counter-based stream keyed by (seed, cell index), not from the generator's main stream: the cells,
// forms, rotations and sizes of a run do not depend on the chip settings (common random numbers for
// the settings search in match.h), and the count is monotone in mean_count for a given rock.
#pragma once
#include <cstdint>
#include <nlohmann/json.hpp>
#include <span>

#include "ballast/shape/convex_polyhedron.h"

namespace ballast::generate {

// Upper bound on mean_count: beyond it chips wear the rock toward a sphere-like polyhedron and the
// cost grows linearly (a few microseconds per chip).
inline constexpr double kMaxChipMeanCount = 60.0;

struct ChipSettings {
  double mean_count = 0.0;  // mean chips per rock; 0: no chipping (the default)
  double count_spread = 0.0;  // 0..1: the per-rock Poisson mean is uniform in mean_count * (1 -+ spread)
  double depth_lo = 0.05;   // chip depth / r_eq ~ U(depth_lo, depth_hi), 0 < lo <= hi < 1
  double depth_hi = 0.20;
  bool enabled() const { return mean_count > 0.0; }
};

// std::invalid_argument naming the setting and what was expected.
void validate_chip_settings(const ChipSettings& c);
nlohmann::json to_json(const ChipSettings& c);

// The draws for one rock: a stream of uniforms in [0, 1) keyed by (seed, index); splitmix64.
class ChipStream {
 public:
  ChipStream(std::uint64_t seed, std::uint64_t index);
  double uniform01();

 private:
  std::uint64_t state_;
};

struct Chip {
  Vec3 direction = Vec3::UnitZ();  // unit: where the blow comes from (outward)
  double depth_fraction = 0.1;     // depth / r_eq
};
// One chip's draws from the stream: depth ~ U(lo, hi), then a uniform direction.
Chip draw_chip(const ChipSettings& c, ChipStream& stream);

// Smallest k with P(Poisson(mean) <= k) > u (inversion); 0 when mean is 0. Monotone in mean and u.
int poisson_from_uniform(double mean, double u);
// A rock's chip count: its mean from w, then the count (two draws, whatever the settings).
int draw_chip_count(const ChipSettings& c, ChipStream& stream);

// Cuts the rock by the chips, in turn. `chip_faces`, when
// given, receives how many faces of the result chips made (a later chip can take an earlier one's).
// Errors: GeometryError if the kernel refuses the result (a face below its area threshold).
ConvexPolyhedron chip_corners(const ConvexPolyhedron& rock, std::span<const Chip> chips, int* chip_faces = nullptr);

}  // namespace ballast::generate
