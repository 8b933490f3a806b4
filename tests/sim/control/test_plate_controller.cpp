// The plate controller on an elastic sample with a closed form: a 20 mm cube between a floor facet
// and a plate, no crushing. Loading to a force, holding it, load-unload cycles, and a compliant frame
// (crosshead = plate + F / k).
#include <catch2/catch.hpp>

#include "ballast/sim/scenarios/load_test.h"
#include "ballast/sim/sim_error.h"
#include "sim_fixtures.h"

using namespace ballast;
using namespace ballast::sim;
using namespace ballast::sim::test;

namespace {

struct Press {
  Simulation sim;
  std::int64_t plate = -1;
};

// The cube's top face is pressed by the plate's bottom face, the cube's bottom into the floor: two
// contacts in series, F = k_v A delta each, so the plate travel past touching is 2 F / (k_v A).
Press press(double kv) {
  World w;
  const int rock = w.materials.add(material("rock", 2.0 * kv, 0.0, 30.0));
  Material st = material("steel", 2.0 * kv, 0.0, 30.0);
  st.crushable = false;
  const int steel = w.materials.add(st);
  add_facets(w, square_facets(Vec3(0.3, 0.3, 0.0), Vec3::UnitZ(), 1.0), steel);
  const double a = 0.02;
  add_rock(w, cube(a, Vec3(0.3, 0.3, 0.0)), rock);  // away from the square's diagonals
  const int p = w.add(make_body(box(0.05, 0.05, 0.01, Vec3(0.285, 0.285, a)), steel, BodyKind::driven, 0.0));
  const std::int64_t id = w.bodies[p].id;
  EngineSettings s;
  s.gravity_m_s2.setZero();
  s.damping = 0.8;
  return {Simulation(std::move(w), s), id};
}

LoadTestResult run(Press& p, const ControlProgram& program) {
  PlateController c(program);
  LoadTestOptions o;
  o.record_every = 5;
  return run_load_test(p.sim, p.plate, c, nullptr, o, {});
}

}  // namespace

TEST_CASE("load to a force, unload to zero: the elastic curve F = k_v A delta / 2 both ways", "[sim][control]") {
  const double kv = 1e10, A = 4e-4, peak = 2000.0;
  Press p = press(kv);
  const LoadTestResult r = run(p, ControlProgram::to_peak(peak, 0.01));
  CHECK(r.peak_force_N >= peak);
  CHECK(r.peak_force_N < 1.02 * peak);
  // Quasi-static: the force follows the travel on both branches (damped, slow plate).
  int checked = 0;
  for (const CurveSample& s : r.curve)
    if (s.force_N > 0.2 * peak) {
      CHECK(s.force_N == Approx(0.5 * kv * A * s.plate_m).epsilon(0.03));
      ++checked;
    }
  CHECK(checked > 20);
  CHECK(r.curve.back().phase == Phase::unload);
  CHECK(r.final_plate_m < 0.1 * r.max_plate_m);  // elastic: back to (nearly) where it touched
  // The curve ends at the run's end (a sample every 5 steps, and the last state always): force back to zero.
  CHECK(r.curve.back().plate_m == r.final_plate_m);
  CHECK(r.curve.back().force_N <= 0.0);
}

TEST_CASE("hold at a force: the servo keeps it, then unloads", "[sim][control]") {
  const double kv = 1e10, peak = 2000.0;
  Press p = press(kv);
  const LoadTestResult r = run(p, ControlProgram::to_peak(peak, 0.01, 0.02));
  double t0 = -1, t1 = -1;
  for (const CurveSample& s : r.curve)
    if (s.phase == Phase::hold) {
      if (t0 < 0) t0 = s.time_s;
      t1 = s.time_s;
      CHECK(s.force_N == Approx(peak).epsilon(0.05));
    }
  CHECK(t1 - t0 == Approx(0.02).margin(0.001));
}

TEST_CASE("the laboratory's clock: each segment runs its speed over the laboratory's, a hold its loading speed's", "[sim][control]") {
  const double kv = 1e10, peak = 2000.0, lab = 1e-5;  // loading at 0.01 m/s, unloading at 0.03, hold 0.02 s
  ControlProgram program = ControlProgram::to_peak(peak, 0.01, 0.02, 0, 0.1, 0.03);
  CHECK(PlateController(program).lab_time_per_s() == 1.0);  // no laboratory speed: the simulation's clock
  program.lab_speed_m_s = lab;
  Press p = press(kv);
  const LoadTestResult r = run(p, program);
  // Between samples the laboratory's clock advances (speed / lab speed) x the simulated time: 1000
  // while loading and holding, 3000 while unloading (a sample's phase is the one its step ran in).
  int checked[3] = {0, 0, 0};
  for (size_t k = 1; k < r.curve.size(); ++k) {
    const CurveSample &a = r.curve[k - 1], &b = r.curve[k];
    if (a.phase != b.phase) continue;
    const double ratio = b.phase == Phase::unload ? 3000.0 : 1000.0;
    CHECK(b.lab_time_s - a.lab_time_s == Approx(ratio * (b.time_s - a.time_s)).epsilon(1e-9));
    ++checked[static_cast<int>(b.phase)];
  }
  for (int n : checked) CHECK(n > 3);
  ControlProgram bad = program;
  bad.lab_speed_m_s = -1.0;
  CHECK_THROWS_AS(PlateController(bad), InputError);
}

TEST_CASE("load-unload cycles between a low and the peak force, then unload to zero", "[sim][control]") {
  const double kv = 1e10, peak = 2000.0;
  Press p = press(kv);
  const LoadTestResult r = run(p, ControlProgram::to_peak(peak, 0.01, 0.0, 3, 0.25));
  // The phases alternate load, unload four times (three cycles after the first loading).
  std::vector<Phase> runs;
  for (const CurveSample& s : r.curve)
    if (runs.empty() || runs.back() != s.phase) runs.push_back(s.phase);
  CHECK(runs.size() == 8);
  for (size_t i = 0; i < runs.size(); ++i) CHECK(runs[i] == (i % 2 == 0 ? Phase::load : Phase::unload));
  // Each cycle's unloading turns at a quarter of the peak, each loading at the peak.
  double low = 1e300;
  int turns = 0;
  for (size_t k = 1; k + 1 < r.curve.size(); ++k)
    if (r.curve[k - 1].phase == Phase::unload && r.curve[k].phase == Phase::load) {
      ++turns;
      low = std::min(low, r.curve[k].force_N);
      CHECK(r.curve[k].force_N == Approx(0.25 * peak).epsilon(0.05));
    }
  CHECK(turns == 3);
}

TEST_CASE("a compliant frame: crosshead = plate + F / k, more crosshead travel at the same force on both branches",
          "[sim][control]") {
  const double kv = 1e10, A = 4e-4, peak = 2000.0, k_frame = 5e5;  // softer than the sample's 2e6 N/m
  Press rigid = press(kv), soft = press(kv);
  const LoadTestResult r = run(rigid, ControlProgram::to_peak(peak, 0.01));
  ControlProgram program = ControlProgram::to_peak(peak, 0.01);
  program.frame_stiffness_N_m = k_frame;
  const LoadTestResult c = run(soft, program);
  CHECK(c.peak_force_N == Approx(r.peak_force_N).epsilon(0.03));
  int checked = 0;
  for (const CurveSample& s : c.curve) {
    CHECK(s.crosshead_m == Approx(s.plate_m + s.force_N / k_frame).margin(1e-12));
    if (s.force_N > 0.2 * peak) {
      // The sample sees the same curve against its own (plate) travel ...
      CHECK(s.force_N == Approx(0.5 * kv * A * s.plate_m).epsilon(0.03));
      ++checked;
    }
  }
  CHECK(checked > 20);
  // ... and the press records F / k more: at the peak 2000 / 5e5 = 4 mm over the rigid frame's 1 mm.
  CHECK(c.max_crosshead_m - r.max_plate_m == Approx(peak / k_frame).epsilon(0.05));
  CHECK(c.max_crosshead_m > 4.0 * r.max_plate_m);
}

TEST_CASE("an impossible program is refused", "[sim][control]") {
  ControlProgram p;
  CHECK_THROWS_AS(PlateController(p), InputError);
  p = ControlProgram::to_peak(1000.0, -1.0);
  CHECK_THROWS_WITH(PlateController(p), Catch::Contains("positive plate speed"));
  p = ControlProgram::to_peak(1000.0, 0.1);
  p.frame_stiffness_N_m = -5.0;
  CHECK_THROWS_WITH(PlateController(p), Catch::Contains("frame_stiffness_N_m"));
}
