// Corner chipping: one chip on a cube against its analytic result, the count distribution against
// its moments, chipping off = the plain generator exactly, chipping on = more faces on the same rocks.
#include <catch2/catch.hpp>
#include <cmath>
#include <cstdio>

#include "ballast/shape/generate/chipping.h"
#include "ballast/shape/generate/generator.h"
#include "ballast/shape/shape_stats/sieve_size.h"

using namespace ballast;
using namespace ballast::generate;

namespace {

ConvexPolyhedron cube(double half) {
  std::vector<Vec3> pts;
  for (int i = 0; i < 8; ++i) pts.emplace_back(i & 1 ? half : -half, i & 2 ? half : -half, i & 4 ? half : -half);
  return ConvexPolyhedron::from_points(pts);
}

double mean_faces(const std::vector<GeneratedRock>& rocks) {
  double s = 0.0;
  for (const auto& r : rocks) s += r.shape.num_faces();
  return s / static_cast<double>(rocks.size());
}

}  // namespace

TEST_CASE("generate: one chip cuts a cube's corner as the geometry says", "[generate]") {
  const ConvexPolyhedron c = cube(1.0);
  const Vec3 u = Vec3(1, 1, 1).normalized();
  const double fraction = 0.2, h = fraction * c.r_eq();
  int made = -1;
  const Chip chip{u, fraction};
  const ConvexPolyhedron chipped = chip_corners(c, std::span<const Chip>(&chip, 1), &made);
  CHECK(made == 1);
  CHECK(chipped.num_faces() == 7);     // one face more
  CHECK(chipped.num_vertices() == 10);  // the corner becomes three vertices
  // The corner removed is the tetrahedron with legs a = h sqrt(3) along the three axes.
  const double a = h * std::sqrt(3.0);
  CHECK(chipped.volume() == Approx(8.0 - a * a * a / 6.0).epsilon(1e-12));
  CHECK(chipped.max_plane_distance(Vec3(1, 1, 1)) == Approx(h).epsilon(1e-12));
  // A blow along a face normal takes a slab off that face: no new face, the volume drops by 4 h.
  const Chip flat{Vec3::UnitZ(), fraction};
  const ConvexPolyhedron slab = chip_corners(c, std::span<const Chip>(&flat, 1), &made);
  CHECK(slab.num_faces() == 6);
  CHECK(slab.volume() == Approx(8.0 - 4.0 * h).epsilon(1e-12));
  // Depth is capped at half the centroid's distance to the support plane: the centre survives any chip.
  std::vector<Chip> deep(40, Chip{u, 0.99});
  Rng rng(3);
  for (Chip& k : deep) k.direction = random_unit_vector(rng);
  const ConvexPolyhedron worn = chip_corners(c, deep, &made);
  CHECK(worn.contains(Vec3::Zero()));
  CHECK(worn.max_plane_distance(Vec3::Zero()) < 0.0);
  CHECK(worn.volume() < 0.8 * c.volume());
  CHECK(made <= 40);
  CHECK(made > 6);
}

TEST_CASE("generate: chip counts are Poisson with the stated mean and spread", "[generate]") {
  CHECK(poisson_from_uniform(0.0, 0.999) == 0);
  CHECK(poisson_from_uniform(3.0, 0.0) == 0);
  // Monotone in the mean for one uniform (common random numbers in the settings search).
  for (double u : {0.05, 0.3, 0.5, 0.9, 0.999})
    for (double m = 0.5; m < 30.0; m += 0.5) CHECK(poisson_from_uniform(m, u) >= poisson_from_uniform(m - 0.5, u));
  for (double spread : {0.0, 1.0}) {
    ChipSettings c;
    c.mean_count = 7.5;
    c.count_spread = spread;
    const int n = 40000;
    double s = 0.0, s2 = 0.0;
    for (int i = 0; i < n; ++i) {
      ChipStream stream(11, static_cast<std::uint64_t>(i));
      const double k = draw_chip_count(c, stream);
      s += k, s2 += k * k;
    }
    const double mean = s / n, var = s2 / n - mean * mean;
    // Mixed Poisson: Var = E[m] + Var[m] = mean + (mean * spread)^2 / 3.
    const double var_expected = c.mean_count + std::pow(c.mean_count * spread, 2) / 3.0;
    INFO("spread " << spread << ": mean " << mean << ", variance " << var << " (expected " << var_expected << ")");
    CHECK(std::abs(mean - c.mean_count) < 4.0 * std::sqrt(var_expected / n));
    CHECK(var == Approx(var_expected).epsilon(0.05));
  }
  // Directions are uniform on the sphere: the mean of u is near 0 and of u_z^2 near 1/3.
  ChipSettings c;
  Vec3 m = Vec3::Zero();
  double z2 = 0.0;
  for (int i = 0; i < 20000; ++i) {
    ChipStream stream(5, static_cast<std::uint64_t>(i));
    const Chip chip = draw_chip(c, stream);
    CHECK(chip.direction.norm() == Approx(1.0));
    CHECK(chip.depth_fraction >= c.depth_lo);
    CHECK(chip.depth_fraction < c.depth_hi);
    m += chip.direction, z2 += chip.direction.z() * chip.direction.z();
  }
  CHECK((m / 20000).norm() < 0.03);
  CHECK(z2 / 20000 == Approx(1.0 / 3.0).epsilon(0.03));
}

TEST_CASE("generate: chipping off is the plain generator exactly and on the same rocks gain faces", "[generate]") {
  GeneratorSettings plain;
  plain.count = 400;
  plain.seed = 8;
  GeneratorSettings off = plain;
  off.chips.depth_lo = 0.3, off.chips.depth_hi = 0.5;  // ignored while the mean count is 0
  const auto a = generate_rocks(plain), b = generate_rocks(off);
  REQUIRE(a.size() == b.size());
  bool same = true;
  for (size_t i = 0; i < a.size(); ++i) same = same && a[i].shape.vertices() == b[i].shape.vertices();
  CHECK(same);
  // Hard-core 0.6 defaults: the plain mean face count (the Voronoi checks pin 15.24 at 0.7, 15.44 at 0.5).
  const double faces_plain = mean_faces(a);
  CHECK(faces_plain > 14.5);
  CHECK(faces_plain < 16.0);

  GeneratorSettings on = plain;
  on.chips.mean_count = 10.0;
  GeneratorReport report;
  const auto c = generate_rocks(on, &report);
  REQUIRE(c.size() == a.size());
  const double faces_chipped = mean_faces(c);
  std::printf("chipping: mean faces %.2f plain, %.2f with 10 chips per rock (depth 0.05..0.2 r_eq); %ld chips, %ld "
              "chip faces kept\n",
              faces_plain, faces_chipped, report.chips, report.chip_faces);
  CHECK(faces_chipped > faces_plain + 4.0);
  CHECK(report.chips > 8 * 400);
  CHECK(report.chip_faces <= report.chips);
  CHECK(report.chip_faces > report.chips / 2);
  long chips = 0;
  for (size_t i = 0; i < c.size(); ++i) {
    chips += c[i].chips;
    // The same cells, forms and rotations: the imposed ratios match rock by rock.
    CHECK(c[i].form.elongation == a[i].form.elongation);
    const double sieve = sieve_size_m(c[i].shape);
    CHECK(sieve >= on.sieve_lower_m);
    CHECK(sieve < on.sieve_upper_m);
    CHECK(c[i].shape.centroid().norm() < 1e-12);
    const ConvexPolyhedron again = ConvexPolyhedron::from_mesh(c[i].shape.vertices(), c[i].shape.faces());
    CHECK(again.num_faces() == c[i].shape.num_faces());
  }
  CHECK(chips == report.chips);
  // Reproducible.
  const auto d = generate_rocks(on);
  REQUIRE(d.size() == c.size());
  CHECK(d.back().shape.vertices() == c.back().shape.vertices());
  // Recorded.
  const auto j = to_json(on);
  CHECK(j.at("chipping").at("mean_count") == 10.0);
  CHECK(j.at("chipping").at("depth_over_r_eq_uniform") == nlohmann::json({0.05, 0.2}));
  const io::ShapeSet set = make_shape_set(c, on, report);
  CHECK(set.shapes[0].attributes.at("chips") == c[0].chips);
  CHECK(make_shape_set(a, plain, report).shapes[0].attributes.count("chips") == 0);
}

TEST_CASE("generate: bad chip settings name the parameter", "[generate]") {
  auto bad = [](auto change) {
    GeneratorSettings s;
    s.count = 5;
    change(s);
    return s;
  };
  CHECK_THROWS_WITH(generate_rocks(bad([](GeneratorSettings& s) { s.chips.mean_count = -1; })),
                    Catch::Contains("chips"));
  CHECK_THROWS_WITH(generate_rocks(bad([](GeneratorSettings& s) { s.chips.mean_count = 100; })),
                    Catch::Contains("chips"));
  CHECK_THROWS_WITH(generate_rocks(bad([](GeneratorSettings& s) { s.chips.depth_lo = 0; })),
                    Catch::Contains("chip depth"));
  CHECK_THROWS_WITH(generate_rocks(bad([](GeneratorSettings& s) { s.chips.depth_hi = 1.0; })),
                    Catch::Contains("chip depth"));
  CHECK_THROWS_WITH(generate_rocks(bad([](GeneratorSettings& s) { s.chips.depth_lo = 0.3; })),
                    Catch::Contains("chip depth"));
  CHECK_THROWS_WITH(generate_rocks(bad([](GeneratorSettings& s) { s.chips.count_spread = 1.5; })),
                    Catch::Contains("spread"));
}
