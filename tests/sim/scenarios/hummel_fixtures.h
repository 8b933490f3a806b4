// The small Hummel device of the tests (a 60 mm sample of 60 generated rocks, loaded to 10 kN) and
// its rocks, shared by the scenario tests.
#pragma once
#include <vector>

#include "ballast/shape/generate/generator.h"
#include "ballast/sim/scenarios/hummel.h"

namespace ballast::sim::fixtures {

inline HummelSettings small_hummel() {
  HummelSettings s;
  s.sample_height_m = 0.06;
  s.tube_height_m = 0.4;
  s.fill_height_m = 0.15;
  s.peak_forces_N = {10e3};
  return s;
}

inline std::vector<ConvexPolyhedron> generated_rocks(std::uint64_t seed, long count = 60) {
  generate::GeneratorSettings g;
  g.count = count;
  g.seed = seed;
  std::vector<ConvexPolyhedron> out;
  for (auto& r : generate::generate_rocks(g)) out.push_back(std::move(r.shape));
  return out;
}

}  // namespace ballast::sim::fixtures
