// The Voronoi stages of the generator: hard-core nuclei, voro++ cells as kernel polyhedra, and the
// Poisson–Voronoi oracle (docs/shapes.md) with its sampling errors.
#include <catch2/catch.hpp>
#include <cmath>
#include <cstdio>

#include "ballast/shape/convex_polyhedron.h"
#include "ballast/shape/generate/nuclei.h"
#include "ballast/shape/generate/voronoi_cells.h"

using namespace ballast;
using namespace ballast::generate;

namespace {

struct Estimate {
  double value, se;
};

// One tessellation's cells: counts from the kernel polyhedra (which validates them: closed,
// convex, outward), volumes.
struct Batch {
  std::vector<double> faces, vertices, edges, volume;
};

double mean(const std::vector<double>& x) {
  double s = 0;
  for (double v : x) s += v;
  return s / static_cast<double>(x.size());
}

// The five oracle statistics of a pool of cells.
struct Statistics {
  double faces, vertices, edges, edges_per_face, volume_cv;
};
Statistics statistics(const Batch& b) {
  Statistics s{mean(b.faces), mean(b.vertices), mean(b.edges), 0, 0};
  s.edges_per_face = 2.0 * s.edges / s.faces;  // over all faces: 2 sum(E) / sum(F)
  const double m = mean(b.volume);
  double var = 0;
  for (double v : b.volume) var += (v - m) * (v - m);
  s.volume_cv = std::sqrt(var / static_cast<double>(b.volume.size() - 1)) / m;
  return s;
}

// Pooled statistics of `tessellations` periodic tessellations, with standard errors by batch means:
// the spread of the per-tessellation values over sqrt(count). Cells of one tessellation are
// correlated (they tile the cube), so the i.i.d. formula would understate the error.
struct Pooled {
  Estimate faces, vertices, edges, edges_per_face, volume_cv;
  long cells = 0, invalid = 0;
};
Pooled tessellate(std::uint64_t seed, int tessellations, int nuclei_each, double ratio) {
  Rng rng(seed);
  Batch all;
  std::vector<Statistics> per;
  long invalid = 0;
  for (int t = 0; t < tessellations; ++t) {
    Batch b;
    const Nuclei nuclei = sample_hard_core_nuclei(rng, nuclei_each, ratio);
    for_each_periodic_voronoi_cell(nuclei.points, nuclei.side, [&](const VoronoiCell& c) {
      try {
        const ConvexPolyhedron p = ConvexPolyhedron::from_mesh(c.vertices, c.faces);
        b.faces.push_back(p.num_faces());
        b.vertices.push_back(p.num_vertices());
        b.edges.push_back(p.num_edges());
        b.volume.push_back(p.volume());
      } catch (const GeometryError&) {
        ++invalid;  // a face below the kernel's area threshold (see the report on from_mesh)
      }
      return true;
    });
    per.push_back(statistics(b));
    for (auto [to, from] : {std::pair{&all.faces, &b.faces},
                            {&all.vertices, &b.vertices},
                            {&all.edges, &b.edges},
                            {&all.volume, &b.volume}})
      to->insert(to->end(), from->begin(), from->end());
  }
  const Statistics pooled = statistics(all);
  auto se = [&](double Statistics::*field) {
    double m = 0, v = 0;
    for (const auto& s : per) m += s.*field;
    m /= static_cast<double>(per.size());
    for (const auto& s : per) v += (s.*field - m) * (s.*field - m);
    return std::sqrt(v / static_cast<double>(per.size() - 1) / static_cast<double>(per.size()));
  };
  Pooled out;
  out.faces = {pooled.faces, se(&Statistics::faces)};
  out.vertices = {pooled.vertices, se(&Statistics::vertices)};
  out.edges = {pooled.edges, se(&Statistics::edges)};
  out.edges_per_face = {pooled.edges_per_face, se(&Statistics::edges_per_face)};
  out.volume_cv = {pooled.volume_cv, se(&Statistics::volume_cv)};
  out.cells = static_cast<long>(all.volume.size());
  out.invalid = invalid;
  return out;
}

void check_oracle(const char* what, Estimate e, double reference) {
  const double dev = e.value - reference;
  std::printf("  %-16s %.4f +- %.4f (se %.3f %%), reference %.3f, deviation %+.2f se = %+.3f %%\n", what, e.value, e.se,
              100 * e.se / reference, reference, dev / e.se, 100 * dev / reference);
  INFO(what << ": " << e.value << " +- " << e.se << " vs " << reference);
  CHECK(std::abs(dev) < 3.5 * e.se);
  CHECK(std::abs(dev) < 0.005 * reference);
}

}  // namespace

TEST_CASE("generate: hard-core nuclei keep the minimum distance (grid vs brute force)", "[generate]") {
  Rng rng(11);
  for (double ratio : {0.0, 0.3, 0.7, 0.85}) {
    const Nuclei n = sample_hard_core_nuclei(rng, 700, ratio);
    REQUIRE(n.points.size() == 700);
    CHECK(n.side == Approx(std::cbrt(700.0)));
    double closest = 1e300;
    for (size_t i = 0; i < n.points.size(); ++i) {
      CHECK(((n.points[i].array() >= 0.0).all() && (n.points[i].array() < n.side).all()));
      for (size_t j = 0; j < i; ++j) {
        Vec3 d = n.points[i] - n.points[j];
        for (int a = 0; a < 3; ++a) d[a] -= n.side * std::round(d[a] / n.side);
        closest = std::min(closest, d.norm());
      }
    }
    INFO("ratio " << ratio << ", closest pair " << closest);
    CHECK(closest >= ratio);
    if (ratio > 0) CHECK(closest < ratio * 1.2);  // the process packs up to the hard core
  }
  // Tiny counts (fewer than 3 grid cells per axis) wrap the neighbour search onto itself.
  CHECK(sample_hard_core_nuclei(rng, 5, 0.5).points.size() == 5);
  CHECK_THROWS_AS(sample_hard_core_nuclei(rng, 100, 0.9), GeometryError);
  CHECK_THROWS_AS(sample_hard_core_nuclei(rng, 0, 0.5), GeometryError);
}

TEST_CASE("generate: voro++ cells are valid outward kernel polyhedra that fill the periodic cube", "[generate]") {
  Rng rng(3);
  const Nuclei n = sample_hard_core_nuclei(rng, 2000, 0.4);
  double volume = 0, voro_volume = 0;
  int cells = 0;
  for_each_periodic_voronoi_cell(n.points, n.side, [&](const VoronoiCell& c) {
    // from_mesh rejects clockwise (inward) winding, so this also pins voro++'s face order.
    const ConvexPolyhedron p = ConvexPolyhedron::from_mesh(c.vertices, c.faces);
    CHECK(p.num_vertices() - p.num_edges() + p.num_faces() == 2);
    CHECK(p.volume() == Approx(c.volume).epsilon(1e-9));
    CHECK((p.centroid() - c.centroid).norm() < 1e-9);
    CHECK(p.contains(Vec3::Zero()));  // a cell contains its nucleus
    volume += p.volume();
    voro_volume += c.volume;
    ++cells;
    return true;
  });
  CHECK(cells == 2000);
  CHECK(volume == Approx(n.side * n.side * n.side).epsilon(1e-9));
  int visited = 0;
  for_each_periodic_voronoi_cell(n.points, n.side, [&](const VoronoiCell&) { return ++visited < 10; });
  CHECK(visited == 10);
}

TEST_CASE("generate: Poisson-Voronoi oracle (262,144 cells, no minimum distance, no rescaling)", "[generate]") {
  // 64 periodic tessellations of 4096 nuclei: enough for a volume-CV error of about 0.1 %.
  const Pooled p = tessellate(20261213, 64, 4096, 0.0);
  REQUIRE(p.cells + p.invalid == 64 * 4096);
  CHECK(p.invalid < 64 * 4096 / 5000);  // kernel-refused tiny faces: rare, and counted
  std::printf("Poisson-Voronoi oracle over %ld cells (%ld refused by from_mesh):\n", p.cells, p.invalid);
  check_oracle("faces", p.faces, 15.535);
  check_oracle("vertices", p.vertices, 27.071);
  check_oracle("edges", p.edges, 40.606);
  check_oracle("edges per face", p.edges_per_face, 5.228);
  check_oracle("volume CV", p.volume_cv, 0.423);
}

TEST_CASE("generate: a larger minimum distance lowers the mean face count and the volume CV", "[generate]") {
  Estimate last_faces{1e9, 0}, last_cv{1e9, 0};
  std::printf("hard-core trend (8 x 4096 cells each):\n");
  for (double ratio : {0.0, 0.5, 0.7, 0.85}) {
    const Pooled p = tessellate(99, 8, 4096, ratio);
    std::printf("  ratio %.2f: faces %.3f +- %.3f, volume CV %.4f +- %.4f\n", ratio, p.faces.value, p.faces.se,
                p.volume_cv.value, p.volume_cv.se);
    INFO("ratio " << ratio);
    // Each step must be a clear fall, not noise: larger than 3 combined standard errors.
    CHECK(last_faces.value - p.faces.value > 3.0 * std::hypot(last_faces.se, p.faces.se));
    CHECK(last_cv.value - p.volume_cv.value > 3.0 * std::hypot(last_cv.se, p.volume_cv.se));
    last_faces = p.faces;
    last_cv = p.volume_cv;
  }
}
