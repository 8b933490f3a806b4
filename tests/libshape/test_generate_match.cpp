// Shape statistics, the Kolmogorov–Smirnov distance, and the search for generator settings that
// match a target set.
#include <catch2/catch.hpp>
#include <cmath>
#include <cstdio>

#include "ballast/shape/generate/match.h"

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

TEST_CASE("generate: the settings search moves toward the settings that made the target", "[generate]") {
  GeneratorSettings truth;
  truth.count = 300;
  truth.seed = 77;
  const MatchParameters true_parameters{0.2, 0.55, 0.6};
  ShapeStatistics target;
  for (const auto& r : generate_rocks(with_parameters(truth, true_parameters))) target.add(r.shape);

  GeneratorSettings start;  // defaults: hard-core 0.6, equant I/L and S/I ranges centred on 0.85
  start.seed = 1;
  const MatchResult m = match_settings(target, start, 200, 40);
  std::printf(
      "match: total KS %.3f -> %.3f in %d evaluations; hard-core %.3f -> %.3f, I/L %.3f -> %.3f, S/I %.3f -> %.3f"
      " (truth 0.2, 0.55, 0.6)\n",
      m.total_before, m.total_after, m.evaluations, m.before.hard_core_ratio, m.after.hard_core_ratio,
      m.before.elongation_centre, m.after.elongation_centre, m.before.flatness_centre, m.after.flatness_centre);
  CHECK(m.evaluations <= 40);
  CHECK(m.distance_before.size() == 7);
  CHECK(m.total_after < 0.6 * m.total_before);
  CHECK(std::abs(m.after.elongation_centre - 0.55) < std::abs(m.before.elongation_centre - 0.55));
  CHECK(std::abs(m.after.flatness_centre - 0.6) < std::abs(m.before.flatness_centre - 0.6));
  // Deterministic: the same inputs give the same search.
  const MatchResult again = match_settings(target, start, 200, 40);
  CHECK(again.total_after == m.total_after);
  CHECK(again.after.hard_core_ratio == m.after.hard_core_ratio);
  CHECK(m.to_json().at("distance_after").size() == 7);
  start.form = parse_form_spec("mixed:0.5");
  CHECK_THROWS_AS(match_settings(target, start), std::invalid_argument);
}
