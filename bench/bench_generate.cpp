// The Voronoi rock generator on one core: whole rocks per second (nuclei, voro++ cells, form,
// rotation, sizing, kernel validation by from_mesh), and the stages alone to show where time goes.
// Run: build/bin/bench_generate --benchmark_repetitions=3 --benchmark_report_aggregates_only=true
// The figure to read is items_per_second (rocks/s; the bar is 20,000 on one core).
#include <benchmark/benchmark.h>

#include "ballast/shape/generate/generator.h"
#include "ballast/shape/generate/nuclei.h"
#include "ballast/shape/generate/voronoi_cells.h"
#include "ballast/shape/shape_stats/sieve_size.h"

using namespace ballast;
using namespace ballast::generate;

namespace {

void BM_GenerateRocks(benchmark::State& state) {
  GeneratorSettings s;
  s.count = state.range(0);
  s.form = parse_form_spec("mixed:0.3");
  s.hard_core_ratio = 0.6;
  std::uint64_t seed = 1;
  for (auto _ : state) {
    s.seed = seed++;
    auto rocks = generate_rocks(s);
    benchmark::DoNotOptimize(rocks.data());
  }
  state.SetItemsProcessed(state.iterations() * state.range(0));
}
BENCHMARK(BM_GenerateRocks)->Arg(20000)->Unit(benchmark::kMillisecond);

// The same with corner chipping (chipping.h): argument = mean chips per rock, depth 0.05..0.2 r_eq.
void BM_GenerateRocksChipped(benchmark::State& state) {
  GeneratorSettings s;
  s.count = 5000;
  s.form = parse_form_spec("mixed:0.3");
  s.hard_core_ratio = 0.6;
  s.chips.mean_count = static_cast<double>(state.range(0));
  std::uint64_t seed = 1;
  for (auto _ : state) {
    s.seed = seed++;
    auto rocks = generate_rocks(s);
    benchmark::DoNotOptimize(rocks.data());
  }
  state.SetItemsProcessed(state.iterations() * s.count);
}
BENCHMARK(BM_GenerateRocksChipped)->Arg(10)->Arg(20)->Unit(benchmark::kMillisecond);

// Nuclei and voro++ cells only (the floor under the whole generator).
void BM_VoronoiCells(benchmark::State& state) {
  Rng rng(2);
  long cells = 0;
  for (auto _ : state) {
    const Nuclei n = sample_hard_core_nuclei(rng, 4096, state.range(0) / 100.0);
    for_each_periodic_voronoi_cell(n.points, n.side, [&](const VoronoiCell& c) {
      benchmark::DoNotOptimize(c.vertices.data());
      ++cells;
      return true;
    });
  }
  state.SetItemsProcessed(cells);
}
BENCHMARK(BM_VoronoiCells)->Arg(0)->Arg(60)->Unit(benchmark::kMillisecond);

// Hard-core nuclei alone.
void BM_Nuclei(benchmark::State& state) {
  Rng rng(3);
  for (auto _ : state)
    benchmark::DoNotOptimize(sample_hard_core_nuclei(rng, 4096, state.range(0) / 100.0).points.data());
  state.SetItemsProcessed(state.iterations() * 4096);
}
BENCHMARK(BM_Nuclei)->Arg(0)->Arg(60)->Arg(80)->Unit(benchmark::kMillisecond);

// Kernel construction (from_mesh validation) and the sieve box of ready cells, per cell.
struct Cells {
  std::vector<std::vector<Vec3>> vertices;
  std::vector<std::vector<std::vector<int>>> faces;
};
const Cells& sample_cells() {
  static const Cells cells = [] {
    Cells c;
    Rng rng(4);
    const Nuclei n = sample_hard_core_nuclei(rng, 4096, 0.6);
    for_each_periodic_voronoi_cell(n.points, n.side, [&](const VoronoiCell& v) {
      c.vertices.push_back(v.vertices);
      c.faces.push_back(v.faces);
      return true;
    });
    return c;
  }();
  return cells;
}

void BM_FromMesh(benchmark::State& state) {
  const Cells& c = sample_cells();
  size_t i = 0;
  for (auto _ : state) {
    auto p = ConvexPolyhedron::from_mesh(c.vertices[i], c.faces[i]);
    benchmark::DoNotOptimize(p.volume());
    i = (i + 1) % c.vertices.size();
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_FromMesh);

void BM_SieveBox(benchmark::State& state) {
  const Cells& c = sample_cells();
  std::vector<ConvexPolyhedron> shapes;
  for (size_t i = 0; i < 256; ++i) shapes.push_back(ConvexPolyhedron::from_mesh(c.vertices[i], c.faces[i]));
  size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(sieve_size_m(shapes[i]));
    i = (i + 1) % shapes.size();
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_SieveBox);

}  // namespace

BENCHMARK_MAIN();
