// The whole generator: validity, grading, forms, reproducibility, and the sieve-size definition.
#include <catch2/catch.hpp>

#include "ballast/shape/generate/generator.h"
#include "ballast/shape/io/shape_set.h"
#include "ballast/shape/shape_stats/sieve_size.h"
#include "test_io_support.h"

using namespace ballast;
using namespace ballast::generate;

namespace {

ConvexPolyhedron box(double a, double b, double c) {
  std::vector<Vec3> pts;
  for (int i = 0; i < 8; ++i) pts.emplace_back(i & 1 ? a : 0.0, i & 2 ? b : 0.0, i & 4 ? c : 0.0);
  return ConvexPolyhedron::from_points(pts);
}

GeneratorSettings count_settings(long count, const std::string& form, std::uint64_t seed) {
  GeneratorSettings s;
  s.count = count;
  s.form = parse_form_spec(form);
  s.seed = seed;
  return s;
}

}  // namespace

TEST_CASE("generate: sieve size is the intermediate extent of the minimal-width box", "[generate]") {
  const ConvexPolyhedron b = box(0.03, 0.01, 0.02);
  const SieveBox sb = minimal_width_box(b);
  CHECK(sb.small_m == Approx(0.01));
  CHECK(sb.intermediate_m == Approx(0.02));
  CHECK(sb.large_m == Approx(0.03));
  // Rotation- and translation-invariant, homogeneous under scaling.
  Rng rng(5);
  for (int i = 0; i < 20; ++i) {
    const ConvexPolyhedron p = random_tangent_polyhedron(rng, 6 + i, Vec3(1.0, 0.7, 0.4));
    const double s0 = sieve_size_m(p);
    const ConvexPolyhedron q =
        p.transformed(random_rotation(rng).toRotationMatrix(), Vec3(3, -2, 1)).scaled(Vec3::Constant(2.5));
    CHECK(sieve_size_m(q) == Approx(2.5 * s0).epsilon(1e-9));
    const SieveBox qb = minimal_width_box(q);
    CHECK(qb.small_m <= qb.intermediate_m);
    CHECK(qb.intermediate_m <= qb.large_m);
  }
  // The minimal width is exact: equal to the brute-force minimum over every face normal and every
  // cross product of two edges (the edge-edge case is the thinner one for many rocks).
  int edge_edge_wins = 0;
  for (int i = 0; i < 200; ++i) {
    const ConvexPolyhedron p = random_tangent_polyhedron(rng, 8 + i % 20, Vec3(1.0, 0.8, 0.5));
    auto width = [&](Vec3 n) {
      n.normalize();
      double lo = 1e300, hi = -1e300;
      for (const Vec3& v : p.vertices()) lo = std::min(lo, n.dot(v)), hi = std::max(hi, n.dot(v));
      return hi - lo;
    };
    double face_min = 1e300, all_min;
    for (const Plane& pl : p.planes()) face_min = std::min(face_min, width(pl.n));
    all_min = face_min;
    std::vector<Vec3> edges;
    for (int f = 0; f < p.num_faces(); ++f)
      for (size_t k = 0; k < p.face(f).size(); ++k)
        edges.push_back(p.vertices()[p.face(f)[(k + 1) % p.face(f).size()]] - p.vertices()[p.face(f)[k]]);
    for (size_t a = 0; a < edges.size(); ++a)
      for (size_t b = 0; b < a; ++b)
        if (edges[a].cross(edges[b]).norm() > 1e-9 * edges[a].norm() * edges[b].norm())
          all_min = std::min(all_min, width(edges[a].cross(edges[b])));
    edge_edge_wins += all_min < face_min * (1 - 1e-9);
    CHECK(minimal_width_box(p).small_m == Approx(all_min).epsilon(1e-12));
    CHECK(minimal_width_box(p.vertices(), p.faces()).intermediate_m == Approx(sieve_size_m(p)).epsilon(1e-12));
  }
  CHECK(edge_edge_wins > 0);
  // A diagonal square rod: the minimal width comes from its faces, not the coordinate axes.
  const ConvexPolyhedron rod =
      box(0.01, 0.01, 0.05)
          .transformed(Eigen::AngleAxisd(0.7, Vec3(1, 2, 3).normalized()).toRotationMatrix(), Vec3::Zero());
  CHECK(sieve_size_m(rod) == Approx(0.01));
}

TEST_CASE("generate: every rock is valid, within the grading, centred, and counted", "[generate]") {
  for (const char* form : {"equant", "flat", "elongated", "mixed:0.5"}) {
    GeneratorSettings s = count_settings(300, form, 42);
    GeneratorReport report;
    const auto rocks = generate_rocks(s, &report);
    INFO(form);
    REQUIRE(rocks.size() == 300);
    CHECK(report.accepted == 300);
    CHECK(report.cells_drawn == 300 + report.rejected_too_few_vertices + report.rejected_sliver +
                                    report.rejected_invalid_mesh + report.rejected_grading);
    CHECK(report.rejected_grading == 0);
    double mass = 0;
    for (const auto& r : rocks) {
      // Rebuilding from the stored mesh re-runs every kernel check.
      const ConvexPolyhedron again = ConvexPolyhedron::from_mesh(r.shape.vertices(), r.shape.faces());
      CHECK(again.num_faces() == r.shape.num_faces());
      CHECK(r.shape.num_vertices() >= s.min_vertices);
      CHECK(r.shape.volume_by_divergence() == Approx(r.shape.volume()).epsilon(1e-9));
      const double sieve = sieve_size_m(r.shape);
      CHECK(sieve >= s.sieve_lower_m);
      CHECK(sieve < s.sieve_upper_m);
      CHECK(sieve == Approx(r.sieve_size_m));
      CHECK(r.shape.centroid().norm() < 1e-12);
      CHECK(r.mass_kg == Approx(r.shape.volume() * s.density_kg_m3));
      mass += r.mass_kg;
    }
    CHECK(mass == Approx(report.total_mass_kg));
    // 22/32 mm rocks of 2700 kg/m^3 weigh tens of grams (docs/physics.md: about 0.04 kg).
    CHECK(mass / 300 > 0.01);
    CHECK(mass / 300 < 0.08);
  }
}

TEST_CASE("generate: a mass target stops at the first rock that crosses it", "[generate]") {
  GeneratorSettings s;
  s.mass_kg = 1.0;
  GeneratorReport report;
  const auto rocks = generate_rocks(s, &report);
  CHECK(report.total_mass_kg >= 1.0);
  CHECK(report.total_mass_kg - rocks.back().mass_kg < 1.0);
}

TEST_CASE("generate: mixed:0.3 records which rock is flat and which equant", "[generate]") {
  const auto rocks = generate_rocks(count_settings(1000, "mixed:0.3", 7));
  GeneratorReport report;
  (void)generate_rocks(count_settings(1000, "mixed:0.3", 7), &report);
  const io::ShapeSet set = make_shape_set(rocks, count_settings(1000, "mixed:0.3", 7), report);
  long flat = 0;
  double flat_ratio = 0, equant_ratio = 0;
  for (size_t i = 0; i < set.shapes.size(); ++i) {
    const std::string form = set.shapes[i].attributes.at("form");
    REQUIRE((form == "flat" || form == "equant"));
    const SieveBox b = minimal_width_box(rocks[i].shape);
    if (form == "flat")
      ++flat, flat_ratio += b.small_m / b.intermediate_m;
    else
      equant_ratio += b.small_m / b.intermediate_m;
  }
  CHECK(flat == report.flat);
  CHECK(flat + report.equant == 1000);
  CHECK(std::abs(flat - 300) < 60);  // binomial sd 14.5
  // The imposed flatness shows in the measured one.
  CHECK(flat_ratio / flat < 0.8 * equant_ratio / (1000 - flat));
  CHECK(set.provenance.at("generator").at("form").at("flat_fraction") == 0.3);
}

TEST_CASE("generate: the same seed gives a byte-identical .shapes.json, another seed does not", "[generate]") {
  test::TempDir dir;
  auto write = [&](std::uint64_t seed, const std::string& name) {
    const GeneratorSettings s = count_settings(200, "mixed:0.4", seed);
    GeneratorReport report;
    const auto rocks = generate_rocks(s, &report);
    const std::string path = dir.file(name);
    io::write_shape_set(make_shape_set(rocks, s, report), path);
    return test::slurp(path);
  };
  const std::string a = write(123, "a.shapes.json"), b = write(123, "b.shapes.json"), c = write(124, "c.shapes.json");
  CHECK(a.size() > 10000);
  CHECK(a == b);
  CHECK(a != c);
  // A shorter run is a prefix of a longer one (fixed batches), which makes runs comparable.
  const auto few = generate_rocks(count_settings(20, "equant", 9)),
             many = generate_rocks(count_settings(50, "equant", 9));
  for (size_t i = 0; i < few.size(); ++i) CHECK(few[i].shape.vertices() == many[i].shape.vertices());
}

TEST_CASE("generate: bad settings name the parameter", "[generate]") {
  using Catch::Matchers::Contains;
  GeneratorSettings s = count_settings(10, "equant", 1);
  s.count = 0;
  CHECK_THROWS_WITH(generate_rocks(s), Contains("count"));
  s = count_settings(10, "equant", 1);
  s.sieve_lower_m = 0.032, s.sieve_upper_m = 0.022;
  CHECK_THROWS_WITH(generate_rocks(s), Contains("grading"));
  s = count_settings(10, "equant", 1);
  s.hard_core_ratio = 0.95;
  CHECK_THROWS_WITH(generate_rocks(s), Contains("hard-core"));
  CHECK_THROWS_WITH(parse_form_spec("mixed:1.5"), Contains("0 to 1"));
  CHECK_THROWS_WITH(parse_form_spec("mixed:x"), Contains("mixed:RATIO"));
  CHECK_THROWS_WITH(parse_form_spec("round"), Contains("equant, flat, elongated or mixed:RATIO"));
  CHECK(form_spec_text(parse_form_spec("mixed:0.25")) == "mixed:0.25");
}
