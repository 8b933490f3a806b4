// Searches the generator's settings so that its rocks' shape statistics match a target set.
//
// Parameters searched (eight): the hard-core ratio; the centre and half-width of the imposed
// elongation I/L and flatness S/I ranges of one form class (ranges clipped to [0.05, 1]); the mean
// number of corner chips per rock, its per-rock spread, and the centre c of the chip depth range,
// which is [0.4 c, 1.6 c] (the default range 0.05..0.20 has c = 0.125). chipping.h says what a
// chip is.
//
// Distance: the sum over the seven statistics of shape_statistics.h of the two-sample
// Kolmogorov–Smirnov distance between the target and `rocks_per_evaluation` generated rocks, both
// sets after the same small-face / short-edge filter (SmallFaceFilter of shape_stats/descriptors.h,
// the one `ballast stats` and `ballast compare` use): scan-derived polyhedra carry faces and edges
// too small for anyone to count, and the converter drops faces below its own threshold that
// generated rocks keep. Face and vertex counts are describe_rock's filtered counts (small faces'
// planes dropped and the rest intersected again, then short edges contracted); face-area fractions,
// face angles and dihedral angles are those of the same regularised polyhedron (small faces' planes
// dropped; short edges are not contracted for angles); elongation and flatness are the rock's own.
//
// Every evaluation uses the same seed (common random numbers; the chip draws have a stream of their
// own, so the cells do not change with the chip settings), hence the objective is deterministic and
// the search reproducible. Search: first `global_samples` points of a Halton sequence over the whole
// box of parameters (the objective is rough, and a local search from the defaults stalls in its first
// dip), then a compass (coordinate pattern) search from each of the `starts` best points seen (the
// starting settings among the candidates), sharing the evaluations left: steps (hard-core 0.2,
// centres 0.1, half-widths 0.05, chips 4, spread 0.25, depth 0.05) halved when a sweep over the
// coordinates improves nothing, until every step is below 1/16 of its start or the budget is spent.
// Because the search sees one fixed sample, the found settings are checked afterwards on an
// independent sample (another seed, more rocks): the "check" distances, which do not flatter the fit.
#pragma once
#include <nlohmann/json.hpp>
#include <span>
#include <vector>

#include "ballast/shape/generate/generator.h"
#include "ballast/shape/shape_stats/descriptors.h"
#include "ballast/shape/shape_stats/shape_statistics.h"

namespace ballast::generate {

struct MatchParameters {
  double hard_core_ratio = 0.0;
  double elongation_centre = 0.85;      // imposed I/L range: centre -+ half-width
  double elongation_half_width = 0.15;
  double flatness_centre = 0.85;        // imposed S/I range
  double flatness_half_width = 0.15;
  double chip_mean_count = 0.0;         // mean chips per rock
  double chip_count_spread = 0.0;       // 0..1
  double chip_depth_centre = 0.125;     // chip depth range [0.4 c, 1.6 c] (fractions of r_eq)
};

struct MatchOptions {
  int rocks_per_evaluation = 300;
  int global_samples = 64;  // Halton points over the whole search box before the compass searches
  int starts = 3;           // compass searches, from the best points seen
  int max_evaluations = 400;
  int check_rocks = 2000;  // the independent check of the settings before and after
  SmallFaceFilter filter;  // applied to both sets before counting faces and vertices
};

struct MatchResult {
  MatchParameters before, after;
  std::vector<StatisticDistance> distance_before, distance_after;  // on the search sample
  double total_before = 0.0, total_after = 0.0;
  std::vector<StatisticDistance> check_before, check_after;  // on the independent sample
  double check_total_before = 0.0, check_total_after = 0.0;
  int evaluations = 0;
  MatchOptions options;
  GeneratorSettings settings;  // the starting settings with the parameters found applied
  nlohmann::json to_json() const;
};

// regularised(rock, filter) lives in shape_stats/descriptors.h: `compare` reports the same filtered values.
using ballast::regularised;
// Shape statistics after `filter`, as described above. A filter of zeros gives ShapeStatistics::add.
void add_filtered(ShapeStatistics& s, const ConvexPolyhedron& rock, const SmallFaceFilter& filter);
ShapeStatistics filtered_statistics(std::span<const ConvexPolyhedron> rocks, const SmallFaceFilter& filter);

// `start`: count/mass are ignored; its form must be one class (equant, flat or elongated), whose
// ranges, hard-core ratio and chip settings are the starting point (and "before").
// Errors: std::invalid_argument (mixed form, empty target, too few rocks per evaluation).
MatchResult match_settings(std::span<const ConvexPolyhedron> target, const GeneratorSettings& start,
                           const MatchOptions& options = {});

// The settings with the parameters applied (form ranges to the form class of `s`).
GeneratorSettings with_parameters(GeneratorSettings s, const MatchParameters& p);

}  // namespace ballast::generate
