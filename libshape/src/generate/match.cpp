#include "ballast/shape/generate/match.h"

#include <algorithm>
#include <stdexcept>

#include "ballast/shape/generate/nuclei.h"

namespace ballast::generate {
namespace {

constexpr double kHalfWidth = 0.15;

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

AspectRange around(double centre) { return {std::max(0.05, centre - kHalfWidth), std::min(1.0, centre + kHalfWidth)}; }

nlohmann::json parameters_json(const MatchParameters& p) {
  return {{"hard_core_ratio", p.hard_core_ratio},
          {"elongation_I_over_L_range", {around(p.elongation_centre).lo, around(p.elongation_centre).hi}},
          {"flatness_S_over_I_range", {around(p.flatness_centre).lo, around(p.flatness_centre).hi}}};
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

}  // namespace

GeneratorSettings with_parameters(GeneratorSettings s, const MatchParameters& p) {
  s.hard_core_ratio = p.hard_core_ratio;
  FormDistribution& d = searched_class(s.form);
  d.elongation = around(p.elongation_centre);
  d.flatness = around(p.flatness_centre);
  return s;
}

nlohmann::json MatchResult::to_json() const {
  return {{"method",
           "compass search over (hard-core ratio, I/L range centre, S/I range centre), range half-width 0.15; "
           "distance = sum of two-sample Kolmogorov-Smirnov distances, fixed seed"},
          {"evaluations", evaluations},
          {"settings_before", parameters_json(before)},
          {"settings_after", parameters_json(after)},
          {"distance_before", distances_json(distance_before)},
          {"distance_after", distances_json(distance_after)},
          {"total_before", total_before},
          {"total_after", total_after}};
}

MatchResult match_settings(const ShapeStatistics& target, const GeneratorSettings& start, int rocks_per_evaluation,
                           int max_evaluations) {
  if (target.rocks() == 0) throw std::invalid_argument("match: the target set holds no rocks");
  if (start.form.kind == FormSpec::Kind::mixed)
    throw std::invalid_argument("match: searches one form class; give equant, flat or elongated, not mixed");
  if (rocks_per_evaluation < 10) throw std::invalid_argument("match: expected at least 10 rocks per evaluation");
  GeneratorSettings base = start;
  base.count = rocks_per_evaluation;
  base.mass_kg = 0.0;
  FormSpec form = base.form;
  const FormDistribution& d0 = searched_class(form);
  MatchParameters x{start.hard_core_ratio, 0.5 * (d0.elongation.lo + d0.elongation.hi),
                    0.5 * (d0.flatness.lo + d0.flatness.hi)};

  MatchResult r;
  auto evaluate = [&](const MatchParameters& p) {
    ++r.evaluations;
    ShapeStatistics s;
    for (const auto& rock : generate_rocks(with_parameters(base, p))) s.add(rock.shape);
    return statistic_distances(target, s);
  };
  r.before = x;
  {  // "before" is the starting settings exactly as given (their ranges may be narrower than 0.15)
    ++r.evaluations;
    ShapeStatistics s;
    for (const auto& rock : generate_rocks(base)) s.add(rock.shape);
    r.distance_before = statistic_distances(target, s);
  }
  r.total_before = total(r.distance_before);
  std::vector<StatisticDistance> best = r.distance_before;
  double f = r.total_before;
  // Bounds: the sampler's jamming limit; ranges that stay inside (0, 1].
  const double lo[3] = {0.0, 0.2, 0.2}, hi[3] = {kMaxHardCoreRatio, 1.0 - kHalfWidth, 1.0 - kHalfWidth};
  double step[3] = {0.2, 0.1, 0.1};
  auto coord = [](MatchParameters& p, int k) -> double& {
    return k == 0 ? p.hard_core_ratio : k == 1 ? p.elongation_centre : p.flatness_centre;
  };
  while (r.evaluations < max_evaluations && std::max({step[0], step[1], step[2]}) >= 0.01) {
    bool improved = false;
    for (int k = 0; k < 3 && !improved && r.evaluations < max_evaluations; ++k)
      for (double sign : {+1.0, -1.0}) {
        if (r.evaluations >= max_evaluations) break;
        MatchParameters y = x;
        coord(y, k) = std::clamp(coord(x, k) + sign * step[k], lo[k], hi[k]);
        if (coord(y, k) == coord(x, k)) continue;
        auto dy = evaluate(y);
        const double fy = total(dy);
        if (fy < f) {
          x = y, f = fy, best = std::move(dy);
          improved = true;
          break;
        }
      }
    if (!improved)
      for (double& s : step) s *= 0.5;
  }
  r.after = x;
  r.distance_after = best;
  r.total_after = f;
  r.settings = with_parameters(start, x);
  return r;
}

}  // namespace ballast::generate
