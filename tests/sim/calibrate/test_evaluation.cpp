// One calibration run (evaluate): a sample that pulverises is stopped at max_breaks_per_rock and its
// point reported as not run, with the reason; below the cap the run is whole. Each run settles its
// seed's deposit with its own materials, as the recording's sample was settled.
#include <catch2/catch.hpp>
#include <filesystem>

#include "../scenarios/hummel_fixtures.h"
#include "ballast/sim/calibrate/evaluation.h"
#include "ballast/sim/calibrate/features.h"

using namespace ballast;
using namespace ballast::sim;

TEST_CASE("calibrate: a run whose sample breaks more than max_breaks_per_rock times per rock is stopped and left out",
          "[sim][calibrate]") {
  CalibrationProblem p;
  p.settings = fixtures::small_hummel();
  p.parameters.push_back({"f0_Pa_m", 1e4, 1e5, true});
  RecordingInput rec;
  rec.peak_force_N = 10e3;
  p.recordings.push_back(rec);
  const io::ShapeSet pack = deposit_hummel(fixtures::generated_rocks(7), p.settings).pack;
  const long rocks = static_cast<long>(pack.shapes.size());
  EvaluationTask task;
  task.seed = 7;
  task.values = {2e4};  // weak rock: it breaks early and often

  p.max_breaks_per_rock = 0.0;  // no cap: the whole run, and how many breaks it had
  const EvaluationResult whole = evaluate(p, pack, task);
  REQUIRE(whole.ok);
  INFO("breaks without a cap: " << whole.breaks << " for " << rocks << " rocks");
  REQUIRE(whole.breaks >= 4);

  p.max_breaks_per_rock = 2.0 / double(rocks);  // a cap of 2 breaks
  const EvaluationResult capped = evaluate(p, pack, task);
  CHECK_FALSE(capped.ok);
  CHECK(capped.features.empty());
  CHECK(capped.breaks > 2);
  CHECK(capped.breaks < whole.breaks);
  CHECK(capped.steps > 0);
  CHECK(capped.steps < whole.steps);
  CHECK_THAT(capped.error, Catch::Contains("pulverised") && Catch::Contains("max_breaks_per_rock"));

  p.max_breaks_per_rock = double(whole.breaks + 1) / double(rocks);  // above what the run needs: untouched
  const EvaluationResult under = evaluate(p, pack, task);
  REQUIRE(under.ok);
  CHECK(under.features == whole.features);
  CHECK(under.breaks == whole.breaks);
}

TEST_CASE("calibrate: a run settles its seed's deposit with its own materials and repeats, bit for bit, the Hummel test of its settings",
          "[sim][calibrate]") {
  // The recording's sample was settled with the lab's materials; a run of the calibration at those
  // materials must load the same sample, not one settled with the scenario's defaults.
  CalibrationProblem p;
  p.settings = fixtures::small_hummel();
  p.rock_count = 60;
  p.parameters.push_back({"rock_kv_N_m3", 5e10, 5e11, true});
  p.parameters.push_back({"rock_friction_deg", 15.0, 40.0, false});
  RecordingInput rec;
  rec.peak_force_N = 10e3;
  p.recordings.push_back(rec);
  const std::uint64_t seed = 7;
  const std::string cache = (std::filesystem::temp_directory_path() / "ballast_test_deposits").string();
  std::filesystem::remove_all(cache);
  const io::ShapeSet deposit = pack_for_seed(p, seed, cache);
  const io::ShapeSet read_back = pack_for_seed(p, seed, cache);  // from the cache file this time
  REQUIRE(std::filesystem::exists(cache + "/deposit_7_" + p.pack_fingerprint() + ".shapes.json"));
  std::vector<std::vector<double>> features;
  for (const std::vector<double>& v : {std::vector<double>{9e10, 24.0}, std::vector<double>{3e11, 36.0}}) {
    HummelSettings s = p.settings_at(v);
    s.seed = seed;
    const HummelPack filled = fill_hummel(fixtures::generated_rocks(seed, 60), s);  // as make-recording fills
    const HummelResult h = run_hummel_shared(filled.pack, s);
    const std::vector<double> direct = curve_features(curve_points(h.peaks.at(0).test), rec.peak_force_N, rec.spec, {});
    EvaluationTask task;
    task.seed = seed;
    task.values = v;
    const EvaluationResult r = evaluate(p, deposit, task), again = evaluate(p, read_back, task);
    REQUIRE(r.ok);
    INFO("k_v " << v[0] << ", friction " << v[1]);
    CHECK(r.features == direct);
    CHECK(again.features == direct);
    features.push_back(r.features);
  }
  // The materials reach the settling: the two samples differ (and so their curves).
  CHECK(features[0] != features[1]);
  std::filesystem::remove_all(cache);
}
