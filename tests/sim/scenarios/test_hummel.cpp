// The Hummel test as functions: filling and loading in memory, and the command line giving the same
// numbers as the in-memory path.
#include <catch2/catch.hpp>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "ballast/shape/generate/generator.h"
#include "ballast/shape/io/shape_set.h"
#include "ballast/shape/report/plot.h"
#include "ballast/sim/scenarios/hummel.h"
#include "hummel_fixtures.h"
#include "test_resources.h"

using namespace ballast;
using namespace ballast::sim;
namespace fs = std::filesystem;

namespace {

HummelSettings small() { return fixtures::small_hummel(); }
std::vector<ConvexPolyhedron> rocks(std::uint64_t seed) { return fixtures::generated_rocks(seed); }

std::vector<std::vector<std::string>> read_csv(const fs::path& p) {
  std::ifstream in(p);
  std::vector<std::vector<std::string>> rows;
  std::string line;
  while (std::getline(in, line)) {
    std::vector<std::string> cells;
    std::stringstream ss(line);
    std::string c;
    while (std::getline(ss, c, ',')) cells.push_back(c);
    rows.push_back(cells);
  }
  return rows;
}

}  // namespace

TEST_CASE("Hummel: a pack filled in memory, loaded to its peak and back, reproducible", "[sim][hummel][slow]") {
  const HummelSettings s = small();
  const HummelPack a = fill_hummel(rocks(1), s);
  REQUIRE(a.pack.shapes.size() > 20);
  CHECK(a.filling["rocks_in_sample"] == a.pack.shapes.size());
  // The pack is the one a file of it reads back: the same seed fills the same pack, bit for bit.
  const HummelPack b = fill_hummel(rocks(1), s);
  REQUIRE(b.pack.shapes.size() == a.pack.shapes.size());
  for (size_t i = 0; i < a.pack.shapes.size(); ++i) CHECK(a.pack.shapes[i].shape.vertices() == b.pack.shapes[i].shape.vertices());
  const HummelResult r = run_hummel(a.pack, s);
  REQUIRE(r.peaks.size() == 1);
  const HummelPeakResult& p = r.peaks.front();
  CHECK(p.test.peak_force_N >= 10e3);
  CHECK(p.test.curve.front().phase == Phase::load);
  CHECK(p.test.curve.back().phase == Phase::unload);
  CHECK(p.test.curve.back().force_N < 0.01 * 10e3);
  CHECK(p.test.final_plate_m > 0.0);
  CHECK(p.test.final_plate_m < p.test.max_plate_m);
  CHECK(p.mass_after_kg == Approx(p.mass_before_kg).epsilon(1e-12));
  CHECK(p.rocks_after == p.rocks_before + 3 * static_cast<int>(p.test.breaks.size()));
  CHECK(p.psd_before.passing_percent.back() == 100.0);
  for (size_t i = 0; i < p.psd_before.sieve_mm.size(); ++i)
    CHECK(p.psd_after.passing_percent[i] >= p.psd_before.passing_percent[i] - 1e-9);
  // A rigid frame: the crosshead travels with the plate.
  for (const CurveSample& c : p.test.curve) CHECK(c.crosshead_m == c.plate_m);

  // The command line, on the same pack, writes the same numbers (to the 10 digits it prints). Its
  // report needs gnuplot: without it the command fails, so the comparison is skipped (failed under CI).
  if (!test::installed(!report::find_gnuplot().empty(),
                       "gnuplot (Debian package gnuplot-nox), for ballast hummel's report"))
    return;
  const fs::path dir = fs::temp_directory_path() / ("ballast_hummel_cli_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  io::write_shape_set(a.pack, (dir / "pack.shapes.json").string());
  std::ofstream(dir / "small.toml") << "[hummel]\nsample_height_m = 0.06\ntube_height_m = 0.4\nfill_height_m = 0.15\n";
  const std::string cmd = std::string(BALLAST_CLI) + " hummel --config " + (dir / "small.toml").string() + " --pack " +
                          (dir / "pack.shapes.json").string() + " --peak-force 10kN --no-vtk --out " + (dir / "out").string() +
                          " > " + (dir / "log").string() + " 2>&1";
  REQUIRE(std::system(cmd.c_str()) == 0);
  const auto rows = read_csv(dir / "out" / "peak_10kN" / "force_displacement.csv");
  REQUIRE(rows.size() == p.test.curve.size() + 1);
  CHECK(rows[0] == std::vector<std::string>{"time_s", "plate_displacement_m", "crosshead_displacement_m", "force_N", "phase", "breaks"});
  for (size_t i = 0; i < p.test.curve.size(); ++i) {
    const CurveSample& c = p.test.curve[i];
    const auto& row = rows[i + 1];
    CHECK(std::stod(row[0]) == Approx(c.time_s).epsilon(1e-9));
    CHECK(std::stod(row[1]) == Approx(c.plate_m).epsilon(1e-9).margin(1e-15));
    CHECK(std::stod(row[3]) == Approx(c.force_N).epsilon(1e-9).margin(1e-9));
    CHECK(row[4] == to_string(c.phase));
    CHECK(std::stoi(row[5]) == c.breaks);
  }
  const auto events = read_csv(dir / "out" / "peak_10kN" / "events.csv");
  CHECK(events.size() == p.test.breaks.size() + 1);
  fs::remove_all(dir);
}

TEST_CASE("Hummel: a peak the sample cannot reach is an input error, not a run failure", "[sim][hummel]") {
  HummelSettings s = small();
  s.rock.kv_N_m3 = 1e6;
  s.mechanisms.crushing = false;
  s.max_fill_rounds = 1;
  s.fill_height_m = 0.02;
  const HummelPack pack = fill_hummel(rocks(2), s);
  CHECK_THROWS_WITH(run_hummel(pack.pack, s), Catch::Contains("cannot be reached before the plate meets the base"));
}

TEST_CASE("Hummel: an observer that stops the shared loading before a lower peak ends the run without an error",
          "[sim][hummel]") {
  struct StopAt final : RunObserver {
    bool stop(const CurveSample& s) override { return s.force_N > 3e3; }
  } stop_at;
  HummelSettings s = small();
  s.peak_forces_N = {12e3, 6e3};
  const HummelPack pack = fill_hummel(rocks(3), s);
  const HummelResult r = run_hummel_shared(pack.pack, s, {&stop_at});
  CHECK(r.stopped);
  REQUIRE(r.peaks.size() == 2);
  CHECK(r.peaks[0].test.stopped);  // the 12 kN loading, stopped at about 3 kN
  REQUIRE_FALSE(r.peaks[0].test.curve.empty());
  CHECK(r.peaks[0].test.curve.back().force_N > 3e3);
  CHECK(r.peaks[0].test.peak_force_N < 6e3);
  CHECK(r.peaks[1].test.curve.empty());  // 6 kN was never reached
}

TEST_CASE("Hummel: lower peaks branched off one loading give the runs to each peak, bit for bit", "[sim][hummel][slow]") {
  HummelSettings s = small();
  s.peak_forces_N = {12e3, 6e3};
  const HummelPack pack = fill_hummel(rocks(3), s);
  const HummelResult shared = run_hummel_shared(pack.pack, s);
  const HummelResult separate = run_hummel(pack.pack, s);
  REQUIRE(shared.peaks.size() == 2);
  for (size_t p = 0; p < 2; ++p) {
    INFO("peak " << s.peak_forces_N[p]);
    const LoadTestResult &a = shared.peaks[p].test, &b = separate.peaks[p].test;
    CHECK(shared.peaks[p].peak_target_N == s.peak_forces_N[p]);
    REQUIRE(a.curve.size() == b.curve.size());
    bool same = true;
    for (size_t i = 0; i < a.curve.size(); ++i)
      same = same && a.curve[i].plate_m == b.curve[i].plate_m && a.curve[i].force_N == b.curve[i].force_N &&
             a.curve[i].time_s == b.curve[i].time_s && a.curve[i].phase == b.curve[i].phase;
    CHECK(same);
    CHECK(a.breaks.size() == b.breaks.size());
    CHECK(a.final_plate_m == b.final_plate_m);
    CHECK(a.loading_work_J == b.loading_work_J);
    CHECK(a.unloading_work_J == b.unloading_work_J);
    CHECK(shared.peaks[p].psd_after.passing_percent == separate.peaks[p].psd_after.passing_percent);
  }
  // The lower peak's loading branch is the start of the higher one's.
  CHECK(shared.peaks[1].test.curve[10].force_N == shared.peaks[0].test.curve[10].force_N);
}
