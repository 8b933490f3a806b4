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

// One finished run of load_hummel: where it wrote its peak_<F>kN/ directories and what it returned.
struct HummelRunRecord {
  std::string label;  // "seed 1", "seed 1 at 0.05 m/s"
  std::string dir;  // relative to the series' directory
  std::uint64_t seed = 0;
  double plate_speed_m_s = 0.0;
  nlohmann::json summary;  // load_hummel's return value
};

// How curves are compared. Displacement is measured from the seating load (the force first
// reaching seating_fraction of the peak), so that the free travel above packs of different heights
// does not count as scatter; forces are compared on the loading branch at `points` displacements
// from 0 to the smallest loading range of the runs compared.
struct CurveComparison {
  double seating_fraction = 0.01;
  int points = 100;
};

// Reads every run's force_displacement.csv, psd.csv and summary, and writes DIR/summary.json and
// DIR/report.html over the series: per peak force, every seed's curve, mean and spread of the
// results, the RMS force difference between pairs of seeds and, when `speed_check` is given, between
// it and the run of the same seed. Needs at least two seeds. Returns the summary.
nlohmann::json write_hummel_series(const std::vector<HummelRunRecord>& seeds, const HummelRunRecord* speed_check,
                                   const HummelSettings& s, const std::string& dir, const CurveComparison& cmp = {});

}  // namespace ballast::sim
