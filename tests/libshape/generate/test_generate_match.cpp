// Shape statistics, the Kolmogorov–Smirnov distance, and the search for generator settings that
// match a target set.
#include <catch2/catch.hpp>
#include <cmath>
#include <cstdio>

#include "ballast/shape/generate/chipping.h"
#include "ballast/shape/generate/match.h"
#include "ballast/shape/shape_stats/compare.h"

using namespace ballast;
using namespace ballast::generate;

TEST_CASE("generate: Kolmogorov-Smirnov distance of samples, with ties", "[generate]") {
  CHECK(ks_distance({1, 2, 3}, {1, 2, 3}) == 0.0);
  CHECK(ks_distance({1, 2, 3}, {4, 5}) == 1.0);
  CHECK(ks_distance({1, 1, 2, 2}, {1, 2}) == 0.0);  // same distribution, different counts
  CHECK(ks_distance({1, 2, 3, 4}, {3, 4, 5, 6}) == Approx(0.5));
  CHECK(ks_distance({}, {1.0}) == 1.0);
}

TEST_CASE("generate: shape statistics of a box", "[generate]") {
  std::vector<Vec3> pts;
  for (int i = 0; i < 8; ++i) pts.emplace_back(i & 1 ? 4.0 : 0.0, i & 2 ? 2.0 : 0.0, i & 4 ? 1.0 : 0.0);
  const ConvexPolyhedron box = ConvexPolyhedron::from_points(pts);
  ShapeStatistics s;
  s.add(box);
  CHECK(s.faces == std::vector<double>{6});
  CHECK(s.vertices == std::vector<double>{8});
  REQUIRE(s.face_area_fractions.size() == 6);
  double sum = 0;
  for (double a : s.face_area_fractions) sum += a;
  CHECK(sum == Approx(1.0));
  REQUIRE(s.face_angles_rad.size() == 24);
  for (double a : s.face_angles_rad) CHECK(a == Approx(M_PI / 2));
  REQUIRE(s.dihedral_angles_rad.size() == 12);
  for (double a : s.dihedral_angles_rad) CHECK(a == Approx(M_PI / 2));
  CHECK(s.elongation[0] == Approx(0.5));
  CHECK(s.flatness[0] == Approx(0.5));
}

TEST_CASE("generate: the small-face filter drops faces nobody would count, in every statistic but form", "[generate]") {
  // A cube with one corner nipped off: the nip is far below 1 % of the surface.
  std::vector<Vec3> pts;
  for (int i = 0; i < 8; ++i) pts.emplace_back(i & 1 ? 1.0 : -1.0, i & 2 ? 1.0 : -1.0, i & 4 ? 1.0 : -1.0);
  const ConvexPolyhedron cube = ConvexPolyhedron::from_points(pts);
  const Chip nip{Vec3(1, 1, 1).normalized(), 0.01};
  const ConvexPolyhedron nipped = chip_corners(cube, std::span<const Chip>(&nip, 1));
  REQUIRE(nipped.num_faces() == 7);
  SmallFaceFilter none;
  none.min_face_area_fraction = 0.0, none.min_edge_length_ratio = 0.0;
  ShapeStatistics raw, zero, filtered;
  raw.add(nipped);
  add_filtered(zero, nipped, none);
  CHECK(zero.faces == raw.faces);
  CHECK(zero.vertices == raw.vertices);
  CHECK(zero.face_area_fractions == raw.face_area_fractions);
  CHECK(zero.face_angles_rad == raw.face_angles_rad);
  CHECK(zero.dihedral_angles_rad == raw.dihedral_angles_rad);
  add_filtered(filtered, nipped, SmallFaceFilter{});
  CHECK(filtered.faces == std::vector<double>{6});
  CHECK(filtered.vertices == std::vector<double>{8});
  CHECK(filtered.face_area_fractions.size() == 6);
  CHECK(filtered.dihedral_angles_rad.size() == 12);
  for (double a : filtered.dihedral_angles_rad) CHECK(a == Approx(M_PI / 2));
  CHECK(filtered.elongation == raw.elongation);
  CHECK(regularised(cube, SmallFaceFilter{}).num_faces() == 6);
}

TEST_CASE("generate: compare's filtered statistics are the match's own distances", "[generate]") {
  // `compare` must test exactly what `--match` fits (issue 19): the same values, so the same KS distance.
  GeneratorSettings a, b;
  a.count = 40, a.seed = 5, a.chips.mean_count = 6.0;
  b.count = 60, b.seed = 6, b.chips.mean_count = 2.0, b.hard_core_ratio = 0.3;
  std::vector<ConvexPolyhedron> ra, rb;
  for (auto& r : generate_rocks(a)) ra.push_back(r.shape);
  for (auto& r : generate_rocks(b)) rb.push_back(r.shape);
  const SmallFaceFilter filter;
  const auto distances = statistic_distances(filtered_statistics(ra, filter), filtered_statistics(rb, filter));
  const SetComparison c = compare_sets(describe_set(ra, filter), describe_set(rb, filter));
  const std::pair<const char*, const char*> names[] = {{"faces", "faces_filtered"},
                                                       {"vertices", "vertices_filtered"},
                                                       {"face_area_fraction", "face_area_fraction_filtered"},
                                                       {"face_angle", "face_angle_filtered_deg"},
                                                       {"dihedral_angle", "dihedral_angle_filtered_deg"},
                                                       {"elongation", "elongation"},
                                                       {"flatness", "flatness"}};
  REQUIRE(distances.size() == std::size(names));
  for (size_t i = 0; i < distances.size(); ++i) {
    INFO(names[i].first << " vs " << names[i].second);
    CHECK(distances[i].name == names[i].first);
    CHECK(c.find(names[i].second).ks.d == Approx(distances[i].ks).margin(1e-12));
  }
  // The unfiltered per-face values keep the chip faces below 1 %: more of them, and another distance.
  CHECK(c.find("face_area_fraction").a.n > c.find("face_area_fraction_filtered").a.n);
  // And the match record names these statistics for the readers of compare.json.
  MatchResult m;
  CHECK(m.to_json()["targets_in_compare"]["dihedral_angle"] == "dihedral_angle_filtered_deg");
}

TEST_CASE("generate: the settings search moves toward the settings that made the target", "[generate]") {
  // The target: rocks from known settings, with chipping, at another seed.
  GeneratorSettings truth;
  truth.count = 300;
  truth.seed = 77;
  MatchParameters true_parameters;
  true_parameters.hard_core_ratio = 0.2;
  true_parameters.elongation_centre = 0.55, true_parameters.elongation_half_width = 0.15;
  true_parameters.flatness_centre = 0.6, true_parameters.flatness_half_width = 0.15;
  true_parameters.chip_mean_count = 10.0;
  true_parameters.chip_count_spread = 0.5;
  true_parameters.chip_depth_centre = 0.15;
  std::vector<ConvexPolyhedron> target;
  for (const auto& r : generate_rocks(with_parameters(truth, true_parameters))) target.push_back(r.shape);

  GeneratorSettings start;  // defaults: hard-core 0.6, equant I/L and S/I ranges 0.7..1, no chipping
  start.seed = 1;
  MatchOptions options;
  options.rocks_per_evaluation = 200;
  options.global_samples = 16;
  options.starts = 2;
  options.max_evaluations = 90;
  options.check_rocks = 400;
  const MatchResult m = match_settings(target, start, options);
  std::printf(
      "match: total KS %.3f -> %.3f (check %.3f -> %.3f) in %d evaluations; hard-core %.3f -> %.3f, I/L %.3f -> %.3f,"
      " S/I %.3f -> %.3f, chips %.2f -> %.2f (truth 0.2, 0.55, 0.6, 10)\n",
      m.total_before, m.total_after, m.check_total_before, m.check_total_after, m.evaluations,
      m.before.hard_core_ratio, m.after.hard_core_ratio, m.before.elongation_centre, m.after.elongation_centre,
      m.before.flatness_centre, m.after.flatness_centre, m.before.chip_mean_count, m.after.chip_mean_count);
  CHECK(m.evaluations <= 90);
  CHECK(m.distance_before.size() == 7);
  CHECK(m.total_after < 0.5 * m.total_before);
  CHECK(m.check_total_after < 0.5 * m.check_total_before);
  CHECK(std::abs(m.after.elongation_centre - 0.55) < std::abs(m.before.elongation_centre - 0.55));
  CHECK(std::abs(m.after.flatness_centre - 0.6) < std::abs(m.before.flatness_centre - 0.6));
  CHECK(m.after.chip_mean_count > 4.0);  // the face counts call for chips
  CHECK(m.settings.chips.mean_count == m.after.chip_mean_count);
  // Deterministic: the same inputs give the same search.
  const MatchResult again = match_settings(target, start, options);
  CHECK(again.total_after == m.total_after);
  CHECK(again.after.hard_core_ratio == m.after.hard_core_ratio);
  CHECK(again.after.chip_mean_count == m.after.chip_mean_count);
  const auto j = m.to_json();
  CHECK(j.at("distance_after").size() == 7);
  CHECK(j.at("check").at("distance_after").size() == 7);
  CHECK(j.at("filter").at("min_face_area_fraction") == SmallFaceFilter{}.min_face_area_fraction);
  start.form = parse_form_spec("mixed:0.5");
  CHECK_THROWS_AS(match_settings(target, start), std::invalid_argument);
  CHECK_THROWS_AS(match_settings({}, GeneratorSettings{}), std::invalid_argument);
}
