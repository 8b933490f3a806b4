// Shape statistics of 100,000 generated rocks on one core (the bar of issue 5: <= 10 s), and the
// parts: per-rock descriptors with and without the small-face filter, the minimal-width box (sieve
// size) alone, the per-set statistics and summaries, and a comparison.
// Run: build/bin/bench_stats --benchmark_repetitions=3 --benchmark_report_aggregates_only=true
// The figure to read is BM_DescribeSet/100000 (real time per 100,000 rocks; items_per_second in rocks/s).
#include <benchmark/benchmark.h>

#include "ballast/shape/generate/generator.h"
#include "ballast/shape/shape_stats/compare.h"
#include "ballast/shape/shape_stats/sieve_size.h"

using namespace ballast;

namespace {

// 100,000 rocks of the default generator (mixed forms, 22/32 grading), built once.
const std::vector<ConvexPolyhedron>& rocks() {
  static const std::vector<ConvexPolyhedron> r = [] {
    generate::GeneratorSettings s;
    s.count = 100000;
    s.form = generate::parse_form_spec("mixed:0.3");
    s.seed = 7;
    std::vector<ConvexPolyhedron> out;
    out.reserve(s.count);
    for (auto& g : generate::generate_rocks(s)) out.push_back(std::move(g.shape));
    return out;
  }();
  return r;
}

void BM_DescribeSet(benchmark::State& state) {
  const auto& all = rocks();
  const std::span<const ConvexPolyhedron> part(all.data(), static_cast<size_t>(state.range(0)));
  for (auto _ : state) {
    SetDescriptors d = describe_set(part);
    benchmark::DoNotOptimize(d.rocks.data());
  }
  state.SetItemsProcessed(state.iterations() * state.range(0));
}
BENCHMARK(BM_DescribeSet)->Arg(100000)->Unit(benchmark::kSecond)->Iterations(1);

// describe_set plus every statistic's summary (what `ballast stats` computes for summary.json).
void BM_StatsSummary(benchmark::State& state) {
  const auto& all = rocks();
  for (auto _ : state) {
    SetDescriptors d = describe_set(all);
    nlohmann::json j = nlohmann::json::object();
    for (const Statistic& s : d.statistics()) j[s.name] = statistic_summary(s);
    benchmark::DoNotOptimize(j.size());
  }
  state.SetItemsProcessed(state.iterations() * static_cast<long>(all.size()));
}
BENCHMARK(BM_StatsSummary)->Unit(benchmark::kSecond)->Iterations(1);

// Per rock, cycling through the set: all descriptors; the minimal-width box alone.
void BM_DescribeRock(benchmark::State& state) {
  const auto& all = rocks();
  PooledValues pooled;
  size_t i = 0;
  for (auto _ : state) {
    if (pooled.face_angle_rad.size() > 1'000'000) pooled.clear();
    benchmark::DoNotOptimize(describe_rock(all[i], {}, &pooled).sieve_size_m);
    i = (i + 1) % all.size();
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_DescribeRock);

void BM_MinimalWidthBox(benchmark::State& state) {
  const auto& all = rocks();
  size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(minimal_width_box(all[i]).intermediate_m);
    i = (i + 1) % all.size();
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_MinimalWidthBox);

// The same without the small-face filter (no faces removed, no edges contracted): the difference is
// the filter's cost (the clipper re-intersecting the large faces' planes, for rocks with small faces).
void BM_DescribeRockNoFilter(benchmark::State& state) {
  const auto& all = rocks();
  SmallFaceFilter none;
  none.min_face_area_fraction = none.min_edge_length_ratio = 0.0;
  PooledValues pooled;
  size_t i = 0;
  for (auto _ : state) {
    if (pooled.face_angle_rad.size() > 1'000'000) pooled.clear();
    benchmark::DoNotOptimize(describe_rock(all[i], none, &pooled).sieve_size_m);
    i = (i + 1) % all.size();
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_DescribeRockNoFilter);

// compare of two halves of the set (50,000 rocks each), every statistic and test.
void BM_CompareHalves(benchmark::State& state) {
  const auto& all = rocks();
  const SetDescriptors a = describe_set(std::span(all.data(), all.size() / 2));
  const SetDescriptors b = describe_set(std::span(all.data() + all.size() / 2, all.size() / 2));
  for (auto _ : state) benchmark::DoNotOptimize(compare_sets(a, b).statistics.size());
}
BENCHMARK(BM_CompareHalves)->Unit(benchmark::kSecond)->Iterations(1);

}  // namespace

BENCHMARK_MAIN();
