// Every strength law against its closed form.
#include <catch2/catch.hpp>
#include <cmath>

#include "ballast/sim/mechanisms/catalogue.h"
#include "ballast/sim/mechanisms/strength_law.h"
#include "sim_fixtures.h"

using namespace ballast;
using namespace ballast::sim;
using namespace ballast::sim::test;

namespace {

std::shared_ptr<const StrengthLaw> law(const std::string& name, const std::vector<std::pair<std::string, double>>& params,
                                       std::uint64_t seed = 1) {
  MechanismSettings m;
  m.crushing = true;
  m.crush_criterion = name;
  m.strength_seed = seed;
  for (const auto& [k, v] : params) m.set(k, v);
  return make_crush_settings(m).strength;
}

Body rock_body(double edge_m, std::int64_t id = 0) {
  Body b = make_body(cube(edge_m), 0, BodyKind::dynamic, 2700.0);
  b.id = id;
  return b;
}

Mat3 uniaxial(double compression_Pa) { return Mat3(Vec3(0.0, 0.0, -compression_Pa).asDiagonal()); }

}  // namespace

TEST_CASE("seed strength: f0 / r_eq for any stress state", "[sim][mechanisms][strength]") {
  const auto s = law("seed", {{"f0_Pa_m", 6e4}});
  for (double a : {0.01, 0.02, 0.04}) {
    const Body b = rock_body(a);
    const double r_eq = std::cbrt(3.0 / (4.0 * M_PI)) * a;
    CHECK(s->strength_Pa(b, uniaxial(1e6)) == Approx(6e4 / r_eq).epsilon(1e-12));
    CHECK(s->strength_Pa(b, Mat3::Identity()) == Approx(6e4 / r_eq).epsilon(1e-12));
  }
}

TEST_CASE("size-effect strength: the seed's law at alpha 1, size-free at alpha 0, f0 / r_ref at r_ref", "[sim][mechanisms][strength]") {
  const double f0 = 7.5e4, r_ref = 0.015;
  const auto seed = law("seed", {{"f0_Pa_m", f0}});
  const auto one = law("size-effect", {{"f0_Pa_m", f0}, {"size_effect_alpha", 1.0}, {"size_effect_r_ref_m", r_ref}});
  const auto zero = law("size-effect", {{"f0_Pa_m", f0}, {"size_effect_alpha", 0.0}, {"size_effect_r_ref_m", r_ref}});
  const auto half = law("size-effect", {{"f0_Pa_m", f0}, {"size_effect_alpha", 0.5}, {"size_effect_r_ref_m", r_ref}});
  for (double a : {0.008, 0.02, 0.05}) {
    const Body b = rock_body(a);
    const double r = b.shape->local.r_eq();
    CHECK(one->strength_Pa(b, uniaxial(1.0)) == Approx(seed->strength_Pa(b, uniaxial(1.0))).epsilon(1e-12));
    CHECK(zero->strength_Pa(b, uniaxial(1.0)) == Approx(f0 / r_ref).epsilon(1e-12));
    CHECK(half->strength_Pa(b, uniaxial(1.0)) == Approx(f0 / r_ref * std::sqrt(r_ref / r)).epsilon(1e-12));
  }
  // A rock of r_eq = r_ref has strength f0 / r_ref whatever alpha is.
  const double a_ref = r_ref / std::cbrt(3.0 / (4.0 * M_PI));
  const Body ref = rock_body(a_ref);
  CHECK(half->strength_Pa(ref, uniaxial(1.0)) == Approx(f0 / r_ref).epsilon(1e-9));
}

TEST_CASE("Mohr-Coulomb strength: uniaxial compression 2c cos(phi) / (1 - sin(phi)), never under hydrostatic compression",
          "[sim][mechanisms][strength]") {
  const double c0 = 3e4, phi = 30.0;
  const auto s = law("mohr-coulomb", {{"mc_c0_Pa_m", c0}, {"mc_phi_deg", phi}});
  const Body b = rock_body(0.02);
  const double c = c0 / b.shape->local.r_eq(), p = phi * M_PI / 180.0;
  // Uniaxial compression: von Mises = the load, so the strength is the uniaxial compressive strength.
  CHECK(s->strength_Pa(b, uniaxial(1e6)) == Approx(2.0 * c * std::cos(p) / (1.0 - std::sin(p))).epsilon(1e-12));
  // Uniaxial tension breaks it at 2c cos(phi) / (1 + sin(phi)): weaker than in compression.
  CHECK(s->strength_Pa(b, -uniaxial(1e6)) == Approx(2.0 * c * std::cos(p) / (1.0 + std::sin(p))).epsilon(1e-12));
  CHECK(std::isinf(s->strength_Pa(b, -1e6 * Mat3::Identity())));
  // Confinement raises the strength (in von Mises terms: the deviator the rock can carry).
  Mat3 confined = uniaxial(1e6);
  confined(0, 0) = confined(1, 1) = -2e5;
  CHECK(s->strength_Pa(b, confined) > s->strength_Pa(b, uniaxial(1e6)));
}

TEST_CASE("Weibull strength: the failure probability of a rock population follows 1 - exp(-(V/V0)(s/s0)^m)",
          "[sim][mechanisms][strength]") {
  const double s0 = 5e6, V0 = 1.4e-5, m = 3.0;
  const auto s = law("weibull", {{"weibull_sigma0_Pa", s0}, {"weibull_V0_m3", V0}, {"weibull_m", m}}, 7);
  const double a = 0.02, V = a * a * a;
  std::vector<double> strengths;
  for (int id = 0; id < 4000; ++id) strengths.push_back(s->strength_Pa(rock_body(a, id), uniaxial(1.0)));
  std::sort(strengths.begin(), strengths.end());
  // Kolmogorov–Smirnov distance to the Weibull CDF: below the 1 % critical value 1.63 / sqrt(n).
  double ks = 0.0;
  for (size_t i = 0; i < strengths.size(); ++i) {
    const double F = 1.0 - std::exp(-(V / V0) * std::pow(strengths[i] / s0, m));
    ks = std::max({ks, std::abs(F - static_cast<double>(i) / strengths.size()), std::abs(F - (i + 1.0) / strengths.size())});
  }
  CHECK(ks < 1.63 / std::sqrt(4000.0));
  // A rock's strength follows its id and the seed only: the same again, another with another seed.
  const auto again = law("weibull", {{"weibull_sigma0_Pa", s0}, {"weibull_V0_m3", V0}, {"weibull_m", m}}, 7);
  const auto other = law("weibull", {{"weibull_sigma0_Pa", s0}, {"weibull_V0_m3", V0}, {"weibull_m", m}}, 8);
  CHECK(again->strength_Pa(rock_body(a, 17), uniaxial(1.0)) == s->strength_Pa(rock_body(a, 17), uniaxial(1.0)));
  CHECK(other->strength_Pa(rock_body(a, 17), uniaxial(1.0)) != s->strength_Pa(rock_body(a, 17), uniaxial(1.0)));
  // Larger rocks are weaker by (V0/V)^(1/m) at the same quantile.
  CHECK(s->strength_Pa(rock_body(2 * a, 5), uniaxial(1.0)) == Approx(s->strength_Pa(rock_body(a, 5), uniaxial(1.0)) / 2.0).epsilon(1e-12));
}

TEST_CASE("Weibull scatter: the seed's f0 / r_eq times a Weibull factor of median 1, the seed's law as m grows",
          "[sim][mechanisms][strength]") {
  const double f0 = 6e4, m = 3.0, a = 0.02;
  const double r_eq = std::cbrt(3.0 / (4.0 * M_PI)) * a, median = f0 / r_eq;
  const auto s = law("weibull-scatter", {{"f0_Pa_m", f0}, {"weibull_m", m}}, 7);
  std::vector<double> strengths;
  for (int id = 0; id < 4000; ++id) strengths.push_back(s->strength_Pa(rock_body(a, id), uniaxial(1.0)));
  std::sort(strengths.begin(), strengths.end());
  // Kolmogorov–Smirnov distance to F(s) = 1 - exp(-ln 2 (s / median)^m): below the 1 % critical value.
  double ks = 0.0;
  for (size_t i = 0; i < strengths.size(); ++i) {
    const double F = 1.0 - std::exp(-std::log(2.0) * std::pow(strengths[i] / median, m));
    ks = std::max({ks, std::abs(F - static_cast<double>(i) / strengths.size()), std::abs(F - (i + 1.0) / strengths.size())});
  }
  CHECK(ks < 1.63 / std::sqrt(4000.0));
  CHECK(strengths[2000] == Approx(median).epsilon(0.03));
  // The seed's size law at every quantile: a rock twice as large is half as strong.
  CHECK(s->strength_Pa(rock_body(2 * a, 5), uniaxial(1.0)) == Approx(s->strength_Pa(rock_body(a, 5), uniaxial(1.0)) / 2.0).epsilon(1e-12));
  // As m grows the seed's law: at m = 100 every one of 4000 rocks within -10 % .. +3 % of f0 / r_eq (the
  // lowest quantile, about 1e-4, gives 0.91).
  const auto stiff = law("weibull-scatter", {{"f0_Pa_m", f0}, {"weibull_m", 100.0}}, 7);
  const auto seed = law("seed", {{"f0_Pa_m", f0}});
  for (int id = 0; id < 4000; ++id) {
    const double ratio = stiff->strength_Pa(rock_body(a, id), uniaxial(1.0)) / seed->strength_Pa(rock_body(a, id), uniaxial(1.0));
    CHECK(ratio > 0.90);
    CHECK(ratio < 1.03);
  }
}

TEST_CASE("mechanism settings refuse a parameter of a mechanism that is not chosen, and values out of range",
          "[sim][mechanisms][config]") {
  MechanismSettings m;
  m.set("weibull_m", 5.0);
  CHECK_THROWS_WITH(validate(m), Catch::Contains("weibull_m: set, but it belongs to crush_criterion = \"weibull\""));
  m.crush_criterion = "weibull";
  CHECK_NOTHROW(validate(m));
  CHECK_THROWS_WITH(m.set("unloading_stiffness_ratio", 0.5), Catch::Contains("unloading_stiffness_ratio: expected"));
  CHECK_THROWS_WITH(m.set("no_such_key", 1.0), Catch::Contains("not a mechanism parameter"));
  m.crush_criterion = "nope";
  CHECK_THROWS_WITH(validate(m), Catch::Contains("crush_criterion: expected one of seed | weibull"));
}
