// Comparison of two shape sets: a set against itself finds nothing; generated sets that differ by
// form are told apart on exactly the ratios the generator changed; bad input is refused.
#include <catch2/catch.hpp>

#include "ballast/shape/generate/generator.h"
#include "ballast/shape/shape_stats/compare.h"
#include "shape_fixtures.h"

using namespace ballast;

namespace {

SetDescriptors generated(const std::string& form, std::uint64_t seed, long count = 250) {
  generate::GeneratorSettings s;
  s.count = count;
  s.form = generate::parse_form_spec(form);
  s.seed = seed;
  std::vector<ConvexPolyhedron> rocks;
  for (auto& r : generate::generate_rocks(s)) rocks.push_back(std::move(r.shape));
  return describe_set(rocks);
}

const SetDescriptors& equant() {
  static const SetDescriptors s = generated("equant", 21);
  return s;
}

}  // namespace

TEST_CASE("stats: compare(A, A) finds no difference", "[stats]") {
  const SetComparison c = compare_sets(equant(), equant());
  REQUIRE(c.statistics.size() == equant().statistics().size());
  for (const auto& s : c.statistics) {
    INFO(s.name);
    CHECK_FALSE(s.differs);
    CHECK(s.verdict == "no significant difference");
    CHECK(s.ks.d == 0.0);
    CHECK(s.ks.p == 1.0);
    CHECK(s.ad.p >= 0.25);
    CHECK(s.wasserstein == 0.0);
    CHECK(s.l2 == 0.0);
    CHECK(s.a.mean == s.b.mean);
  }
  const nlohmann::json j = c.to_json();
  CHECK(j["alpha"] == 0.05);
  CHECK(j["statistics"].size() == c.statistics.size());
  CHECK(j["small_face_filter"]["min_face_area_fraction"] == 0.01);
}

TEST_CASE("stats: equant vs flat generated sets differ in flatness and L/S, hardly in elongation", "[stats]") {
  // The flat class draws S/I from U(0.4, 0.6) instead of U(0.7, 1) and the same I/L (form.h), so
  // flatness, L/S and sphericity must differ and I/L must not (docs/stats.md discusses the issue's
  // wording "flags flatness and elongation": L/S, the flat-and-elongated ratio, is the one that moves).
  const SetDescriptors flat = generated("flat", 22);
  const SetComparison c = compare_sets(equant(), flat);
  for (const char* name : {"flatness", "L_over_S", "sphericity", "sot_flatness", "S_m"}) {
    INFO(name);
    CHECK(c.find(name).differs);
    CHECK(c.find(name).ks.p < 1e-6);
    CHECK(c.find(name).ad.p <= 0.001);
  }
  CHECK(c.find("flatness").b.mean < c.find("flatness").a.mean - 0.2);
  // I/L is drawn alike: its distributions lie close (with 3000 rocks per set its KS p is 0.6), far
  // closer than the flatness distributions.
  CHECK(c.find("elongation").ks.p > 0.001);
  CHECK(c.find("elongation").wasserstein < 0.1 * c.find("flatness").wasserstein);
}

TEST_CASE("stats: equant vs elongated generated sets differ in elongation", "[stats]") {
  const SetDescriptors elongated = generated("elongated", 23);
  const SetComparison c = compare_sets(equant(), elongated);
  for (const char* name : {"elongation", "L_over_S", "sot_elongation"}) {
    INFO(name);
    CHECK(c.find(name).differs);
    CHECK(c.find(name).ks.p < 1e-6);
  }
  CHECK(c.find("elongation").b.mean < c.find("elongation").a.mean - 0.15);
}

TEST_CASE("stats: two equant sets of different seeds agree on form", "[stats]") {
  const SetDescriptors other = generated("equant", 99);
  const SetComparison c = compare_sets(equant(), other);
  for (const char* name : {"elongation", "flatness", "faces_filtered"}) {
    INFO(name);
    CHECK(c.find(name).ks.p > 0.001);
  }
}

TEST_CASE("stats: compare refuses empty sets and mismatched filters", "[stats]") {
  const SetDescriptors empty;
  CHECK_THROWS_AS(compare_sets(empty, equant()), std::invalid_argument);
  CHECK_THROWS_AS(compare_sets(equant(), empty), std::invalid_argument);
  SmallFaceFilter other;
  other.min_face_area_fraction = 0.02;
  const std::vector<ConvexPolyhedron> one = {test::cube(0.02)};
  CHECK_THROWS_AS(compare_sets(describe_set(one, other), equant()), std::invalid_argument);
  CompareOptions bad;
  bad.alpha = 0.0;
  CHECK_THROWS_AS(compare_sets(equant(), equant(), bad), std::invalid_argument);
  CHECK_THROWS_AS(compare_sets(equant(), equant()).find("no_such_statistic"), std::out_of_range);
}

TEST_CASE("stats: constant statistics compare without an Anderson-Darling test", "[stats]") {
  const std::vector<ConvexPolyhedron> cubes = {test::cube(0.02), test::cube(0.03), test::cube(0.025)};
  const SetDescriptors a = describe_set(cubes);
  const SetComparison c = compare_sets(a, a);
  CHECK_FALSE(c.find("faces").ad_defined);
  CHECK_FALSE(c.find("faces").differs);
  CHECK(c.find("volume_m3").ad_defined);
}

TEST_CASE("stats: per-set summary", "[stats]") {
  Statistic s{"x", "m", "x", true, "mm", 1e3, {}};
  for (int i = 1; i <= 101; ++i) s.values.push_back(i);
  const nlohmann::json j = statistic_summary(s);
  CHECK(j["n"] == 101);
  CHECK(j["mean"].get<double>() == Approx(51.0));
  CHECK(j["median"].get<double>() == 51.0);
  CHECK(j["percentiles"]["25"].get<double>() == 26.0);
  CHECK(j["min"] == 1.0);
  CHECK(j["max"] == 101.0);
  CHECK(j["histogram"]["counts"].size() == 20);
  long total = 0;
  for (const auto& k : j["histogram"]["counts"]) total += k.get<long>();
  CHECK(total == 101);
  CHECK(p_text(0.25, true) == "> 0.25");
  CHECK(p_text(0.001, true) == "< 0.001");
  CHECK(p_text(0.0123, false) == "0.0123");
}

TEST_CASE("stats: sets of one and two rocks compare (no AD test below 4 values)", "[stats]") {
  const std::vector<ConvexPolyhedron> one = {test::cube(0.02)},
                                      two = {test::box(0.03, 0.02, 0.01), test::octahedron(0.02)};
  const SetComparison c = compare_sets(describe_set(one), describe_set(two));
  CHECK_FALSE(c.find("volume_m3").ad_defined);
  CHECK(c.find("face_angle_deg").ad_defined);  // pooled: 24 + 48 corners
  CHECK(std::isinf(c.find("volume_m3").a.half_width));
  CHECK(c.to_json()["statistics"][6]["a"]["ci_half_width"].is_null());
}
