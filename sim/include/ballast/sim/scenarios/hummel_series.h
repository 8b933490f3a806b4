// A Hummel series over packing seeds (docs/hummel.md): the same test on packs filled with different
// seeds shows the scatter a user must expect between samples; a rerun of the first pack at another
// plate speed shows whether loading is quasi-static (its curve must differ from the first seed's by
// less than two seeds' curves differ from each other).
#pragma once
#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "ballast/sim/scenarios/hummel.h"

namespace ballast::sim {

// One finished run of run_hummel in a series.
struct HummelRun {
  std::string label;  // "seed 1", "seed 1 at half speed"
  std::string dir;    // where its files go, relative to the series' directory
  std::uint64_t seed = 0;
  double plate_speed_m_s = 0.0;
  HummelResult result;
};

// How curves are compared: travel from the seating load (the force first reaching seating_fraction
// of the peak), forces on the loading branch at `points` travels from 0 to the shortest branch.
struct CurveComparison {
  double seating_fraction = 0.01;
  int points = 100;
};

// The series' figures per peak force: mean and spread of the results over the seeds, the RMS force
// difference between pairs of seeds and, with a speed check, between it and the run of its seed.
// Needs at least two seeds. Returns {"comparison": ..., "runs": [...], "peaks": [...]}.
nlohmann::json compare_hummel_series(const std::vector<HummelRun>& seeds, const HummelRun* speed_check,
                                     const HummelSettings& s, const CurveComparison& cmp = {});

}  // namespace ballast::sim
