// What `ballast hummel --seeds` writes over a series (each run's own files are hummel_output.h's):
// DIR/report.html (per peak: every seed's curve from the seating load, the table of results with
// mean and spread, the scatter between seeds and the speed check) and DIR/summary.json.
#pragma once
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "ballast/sim/scenarios/hummel_series.h"

namespace ballast::output {

// Returns the series' summary (also written); `comparison` is compare_hummel_series's result.
nlohmann::json write_hummel_series(const std::string& dir, const std::vector<sim::HummelRun>& seeds, const sim::HummelRun* speed_check,
                                   const sim::HummelSettings& s, const sim::CurveComparison& cmp, const nlohmann::json& comparison);

}  // namespace ballast::output
