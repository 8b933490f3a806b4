// The overlap kernel on the candidate pairs of a deposited pack (pairs of rocks whose bounding boxes
// overlap), the pairs the DEM's broad phase hands it, as opposed to bench_intersection's random pairs.
// Run: build/bin/bench_pack_pairs [PACK]   (default ../shared/peers/pack_hummel_yade.txt, the 88 rocks
// Yade deposited in the Hummel tube; any shape file `ballast` reads, e.g. a pack from `ballast hummel`)
// Each call is timed on its own, the pairs visited in turn (so caches and branch predictors do not
// learn one pair); per pair the median over the passes, then the median and 90th percentile over
// pairs, for all candidate pairs and for the overlapping ones. The timer's own cost (~20 ns) is in.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "ballast/shape/intersection.h"
#include "ballast/shape/io/shape_set.h"

using namespace ballast;

namespace {

struct Quantiles {
  double median_ns = 0.0, p90_ns = 0.0;
};

Quantiles quantiles(std::vector<double> ns) {
  if (ns.empty()) return {};
  std::sort(ns.begin(), ns.end());
  return {ns[ns.size() / 2], ns[ns.size() * 9 / 10]};
}

}  // namespace

int main(int argc, char** argv) {
  const std::string path =
      argc > 1 ? argv[1] : std::string(BALLAST_SOURCE_DIR) + "/../shared/peers/pack_hummel_yade.txt";
  if (argc > 2 || !std::filesystem::exists(path)) {
    std::fprintf(stderr, "bench_pack_pairs: %s: no such pack (usage: bench_pack_pairs [PACK])\n", path.c_str());
    return 2;
  }
  std::vector<ConvexPolyhedron> rocks;
  try {
    for (auto& s : io::read_shapes_any(path).shapes) rocks.push_back(std::move(s.shape));
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench_pack_pairs: %s\n", e.what());
    return 2;
  }
  struct Pair {
    PolyhedronView a, b;
    bool overlapping = false;
  };
  std::vector<Pair> pairs;
  Overlap o;
  for (size_t i = 0; i < rocks.size(); ++i)
    for (size_t j = i + 1; j < rocks.size(); ++j)
      if (rocks[i].bounds().overlaps(rocks[j].bounds())) {
        Pair p{PolyhedronView::of(rocks[i]), PolyhedronView::of(rocks[j])};
        p.overlapping = intersect(p.a, p.b, o);
        pairs.push_back(p);
      }
  const int passes = 200;
  std::vector<std::vector<double>> samples(pairs.size());
  for (int pass = 0; pass < passes; ++pass)
    for (size_t k = 0; k < pairs.size(); ++k) {
      const auto t0 = std::chrono::steady_clock::now();
      benchmark::DoNotOptimize(intersect(pairs[k].a, pairs[k].b, o));
      const auto t1 = std::chrono::steady_clock::now();
      samples[k].push_back(std::chrono::duration<double, std::nano>(t1 - t0).count());
    }
  std::vector<double> all, overlapping, separate;
  for (size_t k = 0; k < pairs.size(); ++k) {
    auto& v = samples[k];
    std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
    all.push_back(v[v.size() / 2]);
    (pairs[k].overlapping ? overlapping : separate).push_back(v[v.size() / 2]);
  }
  std::printf("%s: %zu rocks, %zu candidate pairs (bounding boxes overlap), %zu overlapping\n", path.c_str(),
              rocks.size(), pairs.size(), overlapping.size());
  std::printf("per pair the median over %d passes; over pairs, median (p90):\n", passes);
  for (const auto& [name, ns] : {std::pair{"all candidate pairs", all}, std::pair{"overlapping", overlapping},
                                 std::pair{"not overlapping (rejected, cold)", separate}}) {
    const Quantiles q = quantiles(ns);
    std::printf("  %-34s %6.0f ns (%.0f ns)\n", name, q.median_ns, q.p90_ns);
  }
  return 0;
}
