// The single-rock crush test as a function: its curve and breaks in memory (seed Fig. 6).
#include <catch2/catch.hpp>

#include "ballast/shape/generate/generator.h"
#include "ballast/sim/scenarios/crush_test.h"
#include "sim_fixtures.h"

using namespace ballast;
using namespace ballast::sim;

namespace {

ConvexPolyhedron generated_rock(std::uint64_t seed) {
  generate::GeneratorSettings g;
  g.count = 1;
  g.seed = seed;
  return generate::generate_rocks(g).front().shape;
}

}  // namespace

TEST_CASE("the crush test: rise, break with a force drop, recovery, a second break, deterministic", "[sim][crushing][slow]") {
  CrushTestSettings s;
  int seeds_with_second_break = 0;
  for (std::uint64_t seed : {2, 4}) {
    const CrushTestResult r = run_crush_test(generated_rock(seed), s);
    const auto& c = r.test.curve;
    const int breaks = static_cast<int>(r.test.breaks.size());
    INFO("seed " << seed << ": " << breaks << " breaks");
    REQUIRE(breaks >= 1);
    size_t first = 0;
    while (c[first].breaks == 0) ++first;
    double peak_before = 0.0;
    for (size_t k = 0; k < first; ++k) peak_before = std::max(peak_before, c[k].force_N);
    // Rise: half-way to the first break the force is below the peak before it.
    size_t half = 0;
    while (c[half].plate_m < 0.5 * c[first].plate_m) ++half;
    CHECK(c[half].force_N < 0.7 * peak_before);
    // Drop: within a short travel after the break the force falls below half of it.
    double lowest = peak_before;
    size_t k = first;
    for (; k < c.size() && c[k].plate_m < c[first].plate_m + 0.001; ++k) lowest = std::min(lowest, c[k].force_N);
    CHECK(lowest < 0.5 * peak_before);
    // Recovery: later the pieces carry load again.
    double later = 0.0;
    for (; k < c.size(); ++k) later = std::max(later, c[k].force_N);
    CHECK(later > 0.3 * peak_before);
    if (breaks >= 2) ++seeds_with_second_break;
    // Mass is conserved through every break; every break makes four pieces.
    CHECK(std::abs(r.volume_final_m3 - r.rock_volume_m3) < 1e-12 * r.rock_volume_m3);
    CHECK(r.fragments_final == 1 + 3 * breaks);
    for (const BreakRecord& b : r.test.breaks) {
      CHECK(b.event.fragments.size() == 4);
      CHECK(b.event.von_mises_Pa > b.event.strength_Pa);
    }
    // It ends unloaded, the plate back above its deepest point.
    CHECK(r.test.final_plate_m < r.test.max_plate_m);
  }
  CHECK(seeds_with_second_break >= 1);
  // Same seed, same events, bit for bit.
  const CrushTestResult a = run_crush_test(generated_rock(2), s), b = run_crush_test(generated_rock(2), s);
  REQUIRE(a.test.breaks.size() == b.test.breaks.size());
  for (size_t i = 0; i < a.test.breaks.size(); ++i) {
    CHECK(a.test.breaks[i].event.time_s == b.test.breaks[i].event.time_s);
    CHECK(a.test.breaks[i].force_N == b.test.breaks[i].force_N);
  }
  CHECK(a.test.curve.size() == b.test.curve.size());
}

TEST_CASE("under a held constant load fragmentation stops", "[sim][crushing][slow]") {
  CrushTestSettings s;
  s.max_force_N = 2000.0;  // above the first break's load
  s.max_displacement_m = 0.03;
  s.hold_s = 0.2;
  const CrushTestResult r = run_crush_test(generated_rock(4), s);
  double hold_start = -1.0, hold_end = -1.0;
  for (const CurveSample& c : r.test.curve)
    if (c.phase == Phase::hold) {
      if (hold_start < 0) hold_start = c.time_s;
      hold_end = c.time_s;
    }
  REQUIRE(hold_start > 0.0);
  INFO(r.test.breaks.size() << " breaks; hold from " << hold_start << " to " << hold_end << " s");
  CHECK(!r.test.breaks.empty());
  // The hold lasts its 0.2 s, and the force stays near the held load during its second half.
  CHECK(hold_end - hold_start == Approx(0.2).margin(0.002));
  double sum = 0.0;
  int n = 0;
  for (const CurveSample& c : r.test.curve)
    if (c.phase == Phase::hold && c.time_s > 0.5 * (hold_start + hold_end)) {
      sum += c.force_N;
      ++n;
    }
  REQUIRE(n > 10);
  CHECK(sum / n == Approx(2000.0).epsilon(0.1));
  // No break in the second half of the hold: the smaller pieces are stronger than the held load needs.
  for (const BreakRecord& b : r.test.breaks) CHECK(!(b.event.time_s > 0.5 * (hold_start + hold_end) && b.event.time_s <= hold_end));
}
