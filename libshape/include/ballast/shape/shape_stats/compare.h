// Comparison of two shape sets statistic by statistic, and the per-set summary `ballast stats`
// writes. Per statistic (descriptors.h): means with confidence intervals, Kolmogorov–Smirnov and
// Anderson–Darling tests, Wasserstein and CDF-L2 distances, and a verdict at significance level alpha.
//
// Verdict rule: "differs" when the KS or the AD p-value is below alpha, else "no significant
// difference". No correction for testing many statistics; pooled per-face values of one rock are
// not independent, so their p-values are optimistic (docs/stats.md).
#pragma once
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "ballast/shape/shape_stats/descriptors.h"
#include "ballast/shape/shape_stats/two_sample_tests.h"

namespace ballast {

struct CompareOptions {
  double alpha = 0.05;
  double confidence = 0.95;
};

struct StatisticComparison {
  std::string name, unit, label, display_unit;
  double display_factor = 1.0;
  bool pooled = false;
  MeanCI a, b;
  KsResult ks;
  AdResult ad;
  bool ad_defined = true;  // false when both samples hold one and the same value, or fewer than 4 values in all
  double wasserstein = 0.0, l2 = 0.0;
  bool differs = false;
  std::string verdict;  // "differs (KS p = 0.001, AD p < 0.001)" / "no significant difference"
};

struct SetComparison {
  CompareOptions options;
  SmallFaceFilter filter;
  std::vector<StatisticComparison> statistics;
  const StatisticComparison& find(const std::string& name) const;  // throws std::out_of_range
  nlohmann::json to_json() const;
};

// Both sets must have been described with the same filter (std::invalid_argument otherwise), and
// neither may be empty.
SetComparison compare_sets(const SetDescriptors& a, const SetDescriptors& b, const CompareOptions& options = {});
StatisticComparison compare_statistic(const Statistic& a, const Statistic& b, const CompareOptions& options = {});

// The statistics of the seed paper's check, in its order: mean faces, vertices (both filtered),
// face area, face angle, dihedral angle.
std::vector<std::string> seed_table_statistics();

// n, mean, sd, confidence interval, min, percentiles every 5 %, max; for pooled statistics also a
// histogram (20 equal bins from min to max). Values in the statistic's SI unit.
nlohmann::json statistic_summary(const Statistic& s, double confidence = 0.95);

// p-values as text, honest about clipping: "0.0123", "< 0.001", "> 0.25".
std::string p_text(double p, bool clipped);

}  // namespace ballast
