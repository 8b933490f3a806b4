// The DEM's hot kernel: overlap of two ballast rocks (14-30 faces, 22-32 mm), overlapping by 0.1-5 %
// of the smaller volume, and rejection of near pairs whose bounding boxes overlap but bodies do not.
// Run: build/bin/bench_intersection --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>

#include "ballast/shape/intersection.h"
#include "ballast/shape/random_shapes.h"

using namespace ballast;

namespace {

struct Pair {
  ConvexPolyhedron a, b;
};

ConvexPolyhedron rock(Rng& rng) {
  const int faces = 14 + static_cast<int>(uniform01(rng) * 17);
  const double size = 0.011 + 0.005 * uniform01(rng);  // inradius scale: 22-32 mm rocks
  const double z = uniform01(rng), y = uniform01(rng);  // one draw per statement: arguments have no order
  const Vec3 axes(1.0, 0.75 + 0.25 * y, 0.55 + 0.3 * z);
  auto p = random_tangent_polyhedron(rng, faces, axes * size);
  return p.transformed(random_rotation(rng).toRotationMatrix(), Vec3::Zero());
}

double overlap_volume(const ConvexPolyhedron& a, const ConvexPolyhedron& b) {
  Overlap o;
  intersect(PolyhedronView::of(a), PolyhedronView::of(b), o);
  return o.volume;
}

// Distance along `dir` at which B (centred there) overlaps A by `target` (bisection).
double distance_for(const ConvexPolyhedron& a, const ConvexPolyhedron& b0, const Vec3& dir, double target) {
  double lo = 0.0, hi = 0.2;
  for (int i = 0; i < 60; ++i) {
    const double mid = 0.5 * (lo + hi);
    (overlap_volume(a, b0.translated(mid * dir)) > target ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

std::vector<Pair> make_pairs(bool overlapping) {
  Rng rng(overlapping ? 2026 : 2027);
  std::vector<Pair> pairs;
  while (pairs.size() < 512) {
    auto a = rock(rng);
    auto b = rock(rng);
    a = a.translated(-a.centroid());
    b = b.translated(-b.centroid());
    const Vec3 dir = random_unit_vector(rng);
    const double vmin = std::min(a.volume(), b.volume());
    if (overlapping) {
      const double frac = 0.001 + 0.049 * uniform01(rng);
      pairs.push_back({a, b.translated(distance_for(a, b, dir, frac * vmin) * dir)});
    } else {
      const double touch = distance_for(a, b, dir, 1e-12 * vmin);
      auto bb = b.translated(touch * (1.005 + 0.045 * uniform01(rng)) * dir);
      if (a.bounds().overlaps(bb.bounds()) && overlap_volume(a, bb) == 0.0) pairs.push_back({a, bb});
    }
  }
  return pairs;
}

void BM_OverlappingPair(benchmark::State& state) {
  static const auto pairs = make_pairs(true);
  Overlap o;
  size_t i = 0;
  double faces = 0;
  for (auto _ : state) {
    const Pair& p = pairs[i++ & 511];
    intersect(PolyhedronView::of(p.a), PolyhedronView::of(p.b), o);
    benchmark::DoNotOptimize(o.volume);
    faces += o.crossings.size();
  }
  state.counters["crossings_per_pair"] = faces / state.iterations();
}
BENCHMARK(BM_OverlappingPair);

void BM_OverlappingPairWithNormal(benchmark::State& state) {
  static const auto pairs = make_pairs(true);
  Overlap o;
  size_t i = 0;
  for (auto _ : state) {
    const Pair& p = pairs[i++ & 511];
    intersect(PolyhedronView::of(p.a), PolyhedronView::of(p.b), o);
    benchmark::DoNotOptimize(fit_contact_normal(o.crossings, p.b.centroid() - p.a.centroid()));
  }
}
BENCHMARK(BM_OverlappingPairWithNormal);

// The per-pair distribution as the DEM sees it: the pairs are visited in turn (so caches and branch
// predictors do not learn one pair), each call timed on its own; per pair the median over 100 passes,
// then the median and 90th percentile over pairs (ns). The timer's own cost (~20 ns) is included.
void per_pair_distribution(benchmark::State& state, bool overlapping) {
  static const auto overlap_pairs = make_pairs(true);
  static const auto near_pairs = make_pairs(false);
  const auto& pairs = overlapping ? overlap_pairs : near_pairs;
  Overlap o;
  const int passes = 100;
  std::vector<std::vector<double>> samples(pairs.size());
  std::vector<double> ns;
  for (auto _ : state) {
    for (int pass = 0; pass < passes; ++pass)
      for (size_t k = 0; k < pairs.size(); ++k) {
        const auto a = PolyhedronView::of(pairs[k].a), b = PolyhedronView::of(pairs[k].b);
        const auto t0 = std::chrono::steady_clock::now();
        benchmark::DoNotOptimize(intersect(a, b, o));
        const auto t1 = std::chrono::steady_clock::now();
        samples[k].push_back(std::chrono::duration<double, std::nano>(t1 - t0).count());
      }
  }
  for (auto& v : samples) {
    std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
    ns.push_back(v[v.size() / 2]);
  }
  std::sort(ns.begin(), ns.end());
  state.counters["median_ns"] = ns[ns.size() / 2];
  state.counters["p90_ns"] = ns[ns.size() * 9 / 10];
}
void BM_OverlappingPairDistribution(benchmark::State& state) { per_pair_distribution(state, true); }
BENCHMARK(BM_OverlappingPairDistribution)->Iterations(1)->Unit(benchmark::kMillisecond);
void BM_RejectNearPairColdDistribution(benchmark::State& state) { per_pair_distribution(state, false); }
BENCHMARK(BM_RejectNearPairColdDistribution)->Iterations(1)->Unit(benchmark::kMillisecond);

void BM_RejectNearPairCold(benchmark::State& state) {
  static const auto pairs = make_pairs(false);
  Overlap o;
  size_t i = 0;
  for (auto _ : state) {
    const Pair& p = pairs[i++ & 511];
    benchmark::DoNotOptimize(intersect(PolyhedronView::of(p.a), PolyhedronView::of(p.b), o));
  }
}
BENCHMARK(BM_RejectNearPairCold);

// Temporal coherence: the separating plane found on the previous step is tried first.
void BM_RejectNearPairWithHint(benchmark::State& state) {
  static const auto pairs = make_pairs(false);
  std::vector<IntersectionHint> hints(pairs.size());
  Overlap o;
  for (size_t k = 0; k < pairs.size(); ++k) {
    intersect(PolyhedronView::of(pairs[k].a), PolyhedronView::of(pairs[k].b), o);
    hints[k].separating_plane = o.separating_plane;
  }
  size_t i = 0;
  for (auto _ : state) {
    const size_t k = i++ & 511;
    benchmark::DoNotOptimize(intersect(PolyhedronView::of(pairs[k].a), PolyhedronView::of(pairs[k].b), o, hints[k]));
  }
}
BENCHMARK(BM_RejectNearPairWithHint);

}  // namespace

// For instruction and misprediction counts (they do not drift like timings):
//   valgrind --tool=callgrind --branch-sim=yes --collect-atstart=no --toggle-collect=run_pairs
//            build/bin/bench_intersection --benchmark_filter=Callgrind
// (--toggle-collect=run_near for the near pairs, cold), then callgrind_annotate; divide by 512.
// One call per pair, in turn, after a warm-up pass (the scratch buffers are grown).
namespace {
void intersect_all(const Pair* pairs, size_t n, Overlap* out) {
  for (size_t k = 0; k < n; ++k) intersect(PolyhedronView::of(pairs[k].a), PolyhedronView::of(pairs[k].b), out[k]);
}
}  // namespace
extern "C" __attribute__((noinline)) void run_pairs(const void* pairs, size_t n, void* out) {
  intersect_all(static_cast<const Pair*>(pairs), n, static_cast<Overlap*>(out));
}
extern "C" __attribute__((noinline)) void run_near(const void* pairs, size_t n, void* out) {
  intersect_all(static_cast<const Pair*>(pairs), n, static_cast<Overlap*>(out));
}

namespace {
void BM_CallgrindPasses(benchmark::State& state) {
  static const auto overlap_pairs = make_pairs(true);
  static const auto near_pairs = make_pairs(false);
  std::vector<Overlap> out(overlap_pairs.size());
  intersect_all(overlap_pairs.data(), overlap_pairs.size(), out.data());  // warm-up, not counted
  for (auto _ : state) {
    run_pairs(overlap_pairs.data(), overlap_pairs.size(), out.data());
    run_near(near_pairs.data(), near_pairs.size(), out.data());
  }
}
BENCHMARK(BM_CallgrindPasses)->Iterations(1)->Unit(benchmark::kMillisecond);
}  // namespace

BENCHMARK_MAIN();
