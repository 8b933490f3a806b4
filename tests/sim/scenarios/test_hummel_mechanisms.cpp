// Each mechanism a Hummel config can switch on changes the curve the way physics says, on the same
// filled pack (common random numbers): frame compliance adds F / k to the crosshead travel on both
// branches; the elasto-plastic normal law keeps more permanent set and unloads more steeply; Weibull
// strengths break the first rock at a lower force; a wall friction distinct from the rock's changes
// the curve and shows in the settings.
#include <catch2/catch.hpp>
#include <cmath>

#include "ballast/sim/calibrate/features.h"
#include "ballast/sim/scenarios/hummel.h"
#include "hummel_fixtures.h"

using namespace ballast;
using namespace ballast::sim;

namespace {

HummelSettings small() { return fixtures::small_hummel(); }

const HummelPack& pack() {
  static const HummelPack p = [] {
    return fill_hummel(fixtures::generated_rocks(4), small());
  }();
  return p;
}

struct Measured {
  double load_half = 0, max = 0, recovery_half = 0, permanent = 0;  // crosshead travel from seating, m
  double first_break_N = 0;  // the force of the first break (the peak when none)
  LoadTestResult test;
};

Measured run(const HummelSettings& s) {
  Measured m;
  m.test = run_hummel(pack().pack, s).peaks.front().test;
  FeatureSpec spec;
  spec.load_levels = {0.5};
  spec.unload_levels = {0.5, 0.05};
  const auto f = curve_features(curve_points(m.test), 10e3, spec);
  m.load_half = f[0], m.max = f[1], m.recovery_half = f[2], m.permanent = f[3];
  m.first_break_N = m.test.breaks.empty() ? m.test.peak_force_N : m.test.breaks.front().force_N;
  return m;
}

const Measured& base() {
  static const Measured b = run(small());
  return b;
}

}  // namespace

TEST_CASE("Hummel: frame compliance adds F / k to the crosshead travel on both branches", "[sim][hummel][mechanisms][slow]") {
  HummelSettings s = small();
  s.frame_stiffness_N_m = 5e6;  // 2 mm at 10 kN
  const Measured c = run(s);
  for (const auto& smp : c.test.curve) REQUIRE(smp.crosshead_m - smp.plate_m == Approx(smp.force_N / 5e6).margin(1e-12));
  // From the seating point (2 % of the peak: 0.04 mm of frame) the frame adds about 0.98 mm at half the
  // peak and 1.96 mm at the peak; the pack's own travel changes too (the plate is slower while the
  // frame stretches), so only the direction and the frame's share are asserted.
  CHECK(c.load_half > base().load_half + 0.5e-3);
  CHECK(c.max > base().max + 1.0e-3);
  // Unloading: the frame gives back its 1 mm between the peak and half of it.
  CHECK(c.recovery_half > base().recovery_half + 0.5e-3);
}

TEST_CASE("Hummel: the elasto-plastic normal law keeps more permanent set and unloads more steeply", "[sim][hummel][mechanisms][slow]") {
  HummelSettings s = small();
  s.mechanisms.normal_law = "elastoplastic";
  s.mechanisms.set("unloading_stiffness_ratio", 4.0);
  validate(s);
  const Measured e = run(s);
  CHECK(to_json(s)["mechanisms"].dump().find("elastoplastic") != std::string::npos);
  CHECK(e.permanent > base().permanent);
  CHECK(e.recovery_half < 0.7 * base().recovery_half);  // a 4x stiffer unloading recovers far less
}

TEST_CASE("Hummel: Weibull strengths break the first rock at a lower force", "[sim][hummel][mechanisms][slow]") {
  HummelSettings s = small();
  s.mechanisms.crush_criterion = "weibull";
  s.mechanisms.set("weibull_m", 2.0);
  validate(s);
  const Measured w = run(s);
  CHECK(to_json(s)["mechanisms"].dump().find("weibull") != std::string::npos);
  REQUIRE_FALSE(w.test.breaks.empty());
  CHECK(w.first_break_N < base().first_break_N);
  CHECK(w.test.breaks.size() > base().test.breaks.size());
}

TEST_CASE("Hummel: a rock-steel friction distinct from the rock's changes the curve and shows in the settings", "[sim][hummel][mechanisms][slow]") {
  HummelSettings s = small();
  s.rock_steel_friction_deg = 5.0;
  const Measured f = run(s);
  CHECK(to_json(s)["rock_steel_friction_deg"].get<double>() == 5.0);
  CHECK(std::abs(f.load_half - base().load_half) + std::abs(f.max - base().max) > 1e-5);
}

TEST_CASE("Hummel: viscoelastic contacts travel further to the peak the slower the laboratory's press, and beta 0 is the base curve",
          "[sim][hummel][mechanisms][slow]") {
  HummelSettings s = small();
  s.mechanisms.normal_law = "viscoelastic";
  s.mechanisms.set("creep_fraction", 0.5);
  s.mechanisms.set("creep_time_s", 60.0);
  validate(s);
  CHECK(to_json(s)["mechanisms"].dump().find("viscoelastic") != std::string::npos);
  // 2 mm/min: the loading of a few mm lasts minutes of the laboratory's, tau is one: contacts creep.
  s.lab_speed_m_s = 2e-3 / 60.0;
  const Measured slow = run(s);
  // 2 m/s: the test lasts milliseconds of the laboratory's, nothing creeps: the elastic law's curve, nearly.
  s.lab_speed_m_s = 2.0;
  const Measured fast = run(s);
  CAPTURE(slow.load_half, slow.max, fast.load_half, fast.max, base().load_half, base().max);
  CHECK(slow.max > fast.max + 0.1e-3);
  CHECK(slow.load_half > fast.load_half);
  CHECK(std::abs(fast.max - base().max) < 0.25 * (slow.max - base().max));
  // The laboratory's clock of the slow test: the loading's simulated time x plate speed / lab speed.
  const auto& c = slow.test.curve;
  size_t peak = 0;
  for (size_t k = 0; k < c.size(); ++k)
    if (c[k].phase == Phase::load) peak = k;
  CHECK(c[peak].lab_time_s - c[0].lab_time_s ==
        Approx((c[peak].time_s - c[0].time_s) * s.plate_speed_m_s / (2e-3 / 60.0)).epsilon(1e-9));
  // creep_fraction 0 is the elastic law, step for step.
  s.mechanisms.set("creep_fraction", 0.0);
  s.lab_speed_m_s.reset();
  const Measured off = run(s);
  REQUIRE(off.test.curve.size() == base().test.curve.size());
  for (size_t k = 0; k < off.test.curve.size(); ++k) CHECK(off.test.curve[k].force_N == base().test.curve[k].force_N);
}
