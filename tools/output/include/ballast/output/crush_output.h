// What `ballast crush-test` writes, from the result in memory (sim/scenarios/crush_test.h):
// force_displacement.csv and events.csv (curve_files.h), summary.json, force_displacement.svg (the
// curve with the breaks marked, by gnuplot, when `plot`), and vtk/ (a VtkFrames observer, by the caller).
#pragma once
#include <nlohmann/json.hpp>
#include <string>

#include "ballast/sim/scenarios/crush_test.h"

namespace ballast::output {

// The run's summary (also written to DIR/summary.json); `source` says where the rock came from.
nlohmann::json write_crush_test_outputs(const std::string& dir, const sim::CrushTestSettings& s, const sim::CrushTestResult& r,
                                        const std::string& source, bool plot);

}  // namespace ballast::output
