#include "ballast/shape/generate/match.h"

#include <algorithm>
#include <stdexcept>

#include "ballast/shape/generate/nuclei.h"

namespace ballast::generate {
namespace {

constexpr double kDepthRelWidth = 0.6;  // chip depth range [c (1 - w), c (1 + w)]
constexpr int kParameters = 8;
// Per parameter, in the order of MatchParameters: lower and upper bound, starting step.
constexpr double kLower[kParameters] = {0.0, 0.2, 0.02, 0.2, 0.02, 0.0, 0.0, 0.02};
constexpr double kUpper[kParameters] = {kMaxHardCoreRatio, 0.95, 0.4, 0.95, 0.4, 40.0, 1.0, 0.99 / (1.0 + kDepthRelWidth)};
constexpr double kStep[kParameters] = {0.2, 0.1, 0.05, 0.1, 0.05, 4.0, 0.25, 0.05};

FormDistribution& searched_class(FormSpec& f) {
  switch (f.kind) {
    case FormSpec::Kind::flat:
      return f.flat;
    case FormSpec::Kind::elongated:
      return f.elongated;
    default:
      return f.equant;
  }
}

AspectRange around(double centre, double half_width) {
  return {std::max(0.05, centre - half_width), std::min(1.0, centre + half_width)};
}

nlohmann::json parameters_json(const MatchParameters& p) {
  return {{"hard_core_ratio", p.hard_core_ratio},
          {"elongation_I_over_L_range",
           {around(p.elongation_centre, p.elongation_half_width).lo, around(p.elongation_centre, p.elongation_half_width).hi}},
          {"flatness_S_over_I_range",
           {around(p.flatness_centre, p.flatness_half_width).lo, around(p.flatness_centre, p.flatness_half_width).hi}},
          {"chip_mean_count", p.chip_mean_count},
          {"chip_count_spread", p.chip_count_spread},
          {"chip_depth_over_r_eq_range",
           {p.chip_depth_centre * (1.0 - kDepthRelWidth), p.chip_depth_centre * (1.0 + kDepthRelWidth)}}};
}

nlohmann::json distances_json(const std::vector<StatisticDistance>& d) {
  nlohmann::json j = nlohmann::json::object();
  for (const auto& s : d) j[s.name] = s.ks;
  return j;
}

double total(const std::vector<StatisticDistance>& d) {
  double t = 0.0;
  for (const auto& s : d) t += s.ks;
  return t;
}

// The radical inverse of i in a prime base: the Halton sequence, a deterministic even cover of [0, 1).
double radical_inverse(int i, int base) {
  double f = 1.0, r = 0.0;
  for (; i > 0; i /= base) {
    f /= base;
    r += f * (i % base);
  }
  return r;
}

double& coord(MatchParameters& p, int k) {
  double* const fields[kParameters] = {&p.hard_core_ratio,   &p.elongation_centre,     &p.elongation_half_width,
                                       &p.flatness_centre,   &p.flatness_half_width,   &p.chip_mean_count,
                                       &p.chip_count_spread, &p.chip_depth_centre};
  return *fields[k];
}

}  // namespace

void add_filtered(ShapeStatistics& s, const ConvexPolyhedron& rock, const SmallFaceFilter& filter) {
  const RockDescriptors d = describe_rock(rock, filter);
  s.add(regularised(rock, filter));
  s.faces.back() = d.faces_filtered;
  s.vertices.back() = d.vertices_filtered;
  // The form ratios of the rock itself (regularising moves its extents by a hair, if at all).
  s.elongation.back() = d.elongation;
  s.flatness.back() = d.flatness;
}

ShapeStatistics filtered_statistics(std::span<const ConvexPolyhedron> rocks, const SmallFaceFilter& filter) {
  ShapeStatistics s;
  for (const auto& r : rocks) add_filtered(s, r, filter);
  return s;
}

GeneratorSettings with_parameters(GeneratorSettings s, const MatchParameters& p) {
  s.hard_core_ratio = p.hard_core_ratio;
  FormDistribution& d = searched_class(s.form);
  d.elongation = around(p.elongation_centre, p.elongation_half_width);
  d.flatness = around(p.flatness_centre, p.flatness_half_width);
  s.chips.mean_count = p.chip_mean_count;
  s.chips.count_spread = p.chip_count_spread;
  s.chips.depth_lo = p.chip_depth_centre * (1.0 - kDepthRelWidth);
  s.chips.depth_hi = p.chip_depth_centre * (1.0 + kDepthRelWidth);
  return s;
}

nlohmann::json MatchResult::to_json() const {
  return {{"method",
           "compass search over (hard-core ratio, I/L range centre and half-width, S/I range centre and half-width, "
           "chip mean count, chip count spread, chip depth centre c); chip depth range [0.4 c, 1.6 c]; distance = sum of "
           "two-sample Kolmogorov-Smirnov distances, both sets after the same small-face filter (counts: "
           "describe_rock's filtered counts; face areas and angles: the regularised polyhedron; form: the rock); "
           "Halton points over the box, then compass searches from the best; fixed seed (common random numbers); "
           "checked on an independent sample"},
          {"filter",
           {{"min_face_area_fraction", options.filter.min_face_area_fraction},
            {"min_edge_length_over_r_eq", options.filter.min_edge_length_ratio},
            {"text", options.filter.text()},
            {"applies_to",
             "both sets: face and vertex counts, face-area fractions, face and dihedral angles (not elongation, "
             "flatness)"}}},
          // The statistics of `ballast compare` (descriptors.h) that are these distances' very values.
          {"targets_in_compare",
           {{"faces", "faces_filtered"},
            {"vertices", "vertices_filtered"},
            {"face_area_fraction", "face_area_fraction_filtered"},
            {"face_angle", "face_angle_filtered_deg"},
            {"dihedral_angle", "dihedral_angle_filtered_deg"},
            {"elongation", "elongation"},
            {"flatness", "flatness"}}},
          {"global_samples", options.global_samples},
          {"starts", options.starts},
          {"max_evaluations", options.max_evaluations},
          {"rocks_per_evaluation", options.rocks_per_evaluation},
          {"evaluations", evaluations},
          {"settings_before", parameters_json(before)},
          {"settings_after", parameters_json(after)},
          {"distance_before", distances_json(distance_before)},
          {"distance_after", distances_json(distance_after)},
          {"total_before", total_before},
          {"total_after", total_after},
          {"check",
           {{"rocks", options.check_rocks},
            {"seed_offset", 1000003},
            {"distance_before", distances_json(check_before)},
            {"distance_after", distances_json(check_after)},
            {"total_before", check_total_before},
            {"total_after", check_total_after}}}};
}

MatchResult match_settings(std::span<const ConvexPolyhedron> target_rocks, const GeneratorSettings& start,
                           const MatchOptions& options) {
  if (target_rocks.empty()) throw std::invalid_argument("match: the target set holds no rocks");
  if (start.form.kind == FormSpec::Kind::mixed)
    throw std::invalid_argument("match: searches one form class; give equant, flat or elongated, not mixed");
  if (options.rocks_per_evaluation < 10) throw std::invalid_argument("match: expected at least 10 rocks per evaluation");
  if (!(options.filter.min_face_area_fraction >= 0.0 && options.filter.min_face_area_fraction < 1.0) ||
      !(options.filter.min_edge_length_ratio >= 0.0 && options.filter.min_edge_length_ratio < 1.0))
    throw std::invalid_argument("match: the small-face filter's thresholds must be in [0, 1)");
  const ShapeStatistics target = filtered_statistics(target_rocks, options.filter);
  GeneratorSettings base = start;
  base.count = options.rocks_per_evaluation;
  base.mass_kg = 0.0;
  FormSpec form = base.form;
  const FormDistribution& d0 = searched_class(form);
  MatchParameters x{start.hard_core_ratio,
                    0.5 * (d0.elongation.lo + d0.elongation.hi),
                    0.5 * (d0.elongation.hi - d0.elongation.lo),
                    0.5 * (d0.flatness.lo + d0.flatness.hi),
                    0.5 * (d0.flatness.hi - d0.flatness.lo),
                    start.chips.mean_count,
                    start.chips.count_spread,
                    0.5 * (start.chips.depth_lo + start.chips.depth_hi)};
  for (int k = 0; k < kParameters; ++k) coord(x, k) = std::clamp(coord(x, k), kLower[k], kUpper[k]);

  MatchResult r;
  r.options = options;
  // Settings whose cells are almost all rejected (e.g. very flat forms: slivers) are infeasible: every
  // distance 1, the largest a KS distance can be.
  auto distances_of = [&](const GeneratorSettings& s) {
    ShapeStatistics g;
    try {
      for (const auto& rock : generate_rocks(s)) add_filtered(g, rock.shape, options.filter);
    } catch (const GeometryError&) {
      g = ShapeStatistics{};
    }
    return statistic_distances(target, g);
  };
  r.before = x;
  // "before" is the starting settings exactly as given (their ranges may differ from the searched shape).
  ++r.evaluations;
  r.distance_before = distances_of(base);
  r.total_before = total(r.distance_before);
  std::vector<StatisticDistance> best = r.distance_before;
  double f = r.total_before;
  struct Point {
    MatchParameters x;
    double f;
    std::vector<StatisticDistance> d;
  };
  std::vector<Point> seen{{x, f, best}};
  // Global stage: Halton points over the whole box of parameters.
  constexpr int kPrimes[kParameters] = {2, 3, 5, 7, 11, 13, 17, 19};
  for (int i = 1; i <= options.global_samples && r.evaluations < options.max_evaluations; ++i) {
    MatchParameters y;
    for (int k = 0; k < kParameters; ++k)
      coord(y, k) = kLower[k] + (kUpper[k] - kLower[k]) * radical_inverse(i, kPrimes[k]);
    ++r.evaluations;
    auto dy = distances_of(with_parameters(base, y));
    const double fy = total(dy);
    seen.push_back({y, fy, std::move(dy)});
  }
  // Local stage: a compass search from each of the best `starts` points (the start settings among
  // the candidates), each with an equal share of the evaluations left; the best end point wins.
  std::stable_sort(seen.begin(), seen.end(), [](const Point& a, const Point& b) { return a.f < b.f; });
  const int starts = std::max(1, std::min<int>(options.starts, static_cast<int>(seen.size())));
  for (int s0 = 0; s0 < starts; ++s0) {
    Point p = seen[s0];
    const int budget_end = r.evaluations + (options.max_evaluations - r.evaluations) / (starts - s0);
    double step[kParameters];
    std::copy(kStep, kStep + kParameters, step);
    auto steps_left = [&] {
      for (int k = 0; k < kParameters; ++k)
        if (step[k] >= kStep[k] / 16.0) return true;
      return false;
    };
    // Sweeps over the coordinates: each tries +step, then -step, and keeps the first that lowers
    // the distance; a sweep without any improvement halves every step.
    while (r.evaluations < budget_end && steps_left()) {
      bool improved = false;
      for (int k = 0; k < kParameters && r.evaluations < budget_end; ++k) {
        // The chip spread and depth are idle while nothing is chipped.
        if ((k == 6 || k == 7) && p.x.chip_mean_count == 0.0) continue;
        for (double sign : {+1.0, -1.0}) {
          if (r.evaluations >= budget_end) break;
          MatchParameters y = p.x;
          coord(y, k) = std::clamp(coord(p.x, k) + sign * step[k], kLower[k], kUpper[k]);
          if (coord(y, k) == coord(p.x, k)) continue;
          ++r.evaluations;
          auto dy = distances_of(with_parameters(base, y));
          const double fy = total(dy);
          if (fy < p.f) {
            p = {y, fy, std::move(dy)};
            improved = true;
            break;
          }
        }
      }
      if (!improved)
        for (double& st : step) st *= 0.5;
    }
    if (p.f < f) x = p.x, f = p.f, best = p.d;
  }
  r.after = x;
  r.distance_after = best;
  r.total_after = f;
  r.settings = with_parameters(start, x);
  if (f >= r.total_before) r.settings = start;  // nothing better found: keep the start exactly

  // The independent check: another seed, more rocks, for the start and the found settings alike.
  if (options.check_rocks > 0) {
    GeneratorSettings check = base;
    check.count = options.check_rocks;
    check.seed = start.seed + 1000003;
    r.check_before = distances_of(check);
    GeneratorSettings found = r.settings;
    found.count = options.check_rocks, found.mass_kg = 0.0, found.seed = check.seed;
    r.check_after = distances_of(found);
    r.check_total_before = total(r.check_before);
    r.check_total_after = total(r.check_after);
  }
  return r;
}

}  // namespace ballast::generate
