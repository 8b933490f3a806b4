// One calibration run (evaluate): a sample that pulverises is stopped at max_breaks_per_rock and its
// point reported as not run, with the reason; below the cap the run is whole.
#include <catch2/catch.hpp>

#include "../scenarios/hummel_fixtures.h"
#include "ballast/sim/calibrate/evaluation.h"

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
  const io::ShapeSet pack = fill_hummel(fixtures::generated_rocks(7), p.settings).pack;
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
