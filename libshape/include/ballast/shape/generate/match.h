// Searches the generator's settings so that its rocks' shape statistics match a target set.
//
// Parameters searched (three): the hard-core ratio, and the centres of the imposed elongation I/L
// and flatness S/I ranges of one form class (each range keeps a half-width of 0.15, clipped to
// (0, 1]). The distance is the sum over the seven statistics of shape_statistics.h of the two-sample
// Kolmogorov–Smirnov distance between the target and `rocks_per_evaluation` generated rocks. Every
// evaluation uses the same seed (common random numbers), so the objective is deterministic and the
// search is reproducible. Search: compass (coordinate pattern) search from the starting settings,
// steps 0.2 / 0.1 / 0.1 halved when no move improves, until the steps fall below 0.01 or the
// evaluation budget is spent.
#pragma once
#include <nlohmann/json.hpp>
#include <vector>

#include "ballast/shape/generate/generator.h"
#include "ballast/shape/shape_stats/shape_statistics.h"

namespace ballast::generate {

struct MatchParameters {
  double hard_core_ratio = 0.0;
  double elongation_centre = 0.85;  // imposed I/L range centre
  double flatness_centre = 0.85;    // imposed S/I range centre
};

struct MatchResult {
  MatchParameters before, after;
  std::vector<StatisticDistance> distance_before, distance_after;
  double total_before = 0.0, total_after = 0.0;
  int evaluations = 0;
  GeneratorSettings settings;  // the starting settings with the parameters found applied
  nlohmann::json to_json() const;
};

// `start`: count/mass are ignored; its form must be one class (equant, flat or elongated), whose
// range centres are the starting point. Errors: std::invalid_argument (mixed form, empty target).
MatchResult match_settings(const ShapeStatistics& target, const GeneratorSettings& start,
                           int rocks_per_evaluation = 300, int max_evaluations = 80);

// The settings with the parameters applied to the form class of `s`.
GeneratorSettings with_parameters(GeneratorSettings s, const MatchParameters& p);

}  // namespace ballast::generate
