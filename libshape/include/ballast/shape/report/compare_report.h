// The HTML report of `ballast compare`: one self-contained page (inline SVG plots by gnuplot, inline
// SVG renderings of example rocks, no external resources) with, in order: the seed paper's table
// (mean faces, vertices, face area, angles, A vs B), every statistic with its means and confidence
// intervals, tests, distances and verdict, overlaid histograms and empirical CDFs per statistic, a
// gallery of example rocks from both sets, the method (filter, tests, verdict rule, units), and the
// provenance of both sets.
#pragma once
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "ballast/shape/convex_polyhedron.h"
#include "ballast/shape/shape_stats/compare.h"

namespace ballast::report {

struct ReportSet {
  std::string label;  // short name shown in legends ("A: scans")
  std::string path;
  std::string units;  // how the file's lengths were read, one line
  nlohmann::json provenance;
  const SetDescriptors* descriptors = nullptr;
  std::vector<std::pair<std::string, ConvexPolyhedron>> examples;  // name, rock
};

// `notes`: lines shown at the top (unit conversions, warnings). Throws PlotError if gnuplot fails.
std::string compare_report_html(const ReportSet& a, const ReportSet& b, const SetComparison& comparison,
                                const std::vector<std::string>& notes);

}  // namespace ballast::report
