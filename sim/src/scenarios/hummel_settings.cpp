// The Hummel test's settings: their checks, their config keys and their echo.
#include <cmath>

#include "ballast/sim/sim_error.h"
#include "hummel_device.h"

namespace ballast::sim {

using hummel_detail::inner_radius;

// A peak force beyond this (N) is refused: 2 MN on the 150 mm tube is 110 MPa, far beyond any
// aggregate test (the Hummel procedure's crushing value relatives go to 400 kN).
constexpr double kMaxPeakForce_N = 2e6;

void validate(const HummelSettings& s) {
  auto pos = [](double v, const char* what) {
    if (!(v > 0.0 && std::isfinite(v))) throw InputError(std::string(what) + ": expected a positive value");
  };
  pos(s.tube_corner_radius_m, "tube_corner_radius_m");
  pos(s.tube_height_m, "tube_height_m");
  pos(s.sample_height_m, "sample_height_m");
  pos(s.plate_thickness_m, "plate_thickness_m");
  pos(s.fill_spacing_factor, "fill_spacing_factor");
  pos(s.fill_height_m, "fill_height_m");
  pos(s.settle_kinetic_J, "settle_kinetic_J");
  pos(s.settle_max_s, "settle_max_s");
  pos(s.plate_speed_m_s, "plate_speed_m_s");
  // A press slower than this would not end its loading in any run time; a faster one is no press.
  if (!(s.plate_speed_m_s >= 1e-4 && s.plate_speed_m_s <= 10.0))
    throw InputError("plate_speed_m_s: expected a crosshead speed from 1e-4 to 10 m/s");
  if (s.unload_speed_m_s != 0.0 && !(s.unload_speed_m_s >= 1e-4 && s.unload_speed_m_s <= 10.0))
    throw InputError("unload_speed_m_s: expected 0 (plate_speed_m_s) or a crosshead speed from 1e-4 to 10 m/s");
  if (s.tube_segments < 3) throw InputError("tube_segments: expected at least 3");
  if (!(s.plate_clearance_m >= 0.0 && s.plate_clearance_m < 0.5 * inner_radius(s)))
    throw InputError("plate_clearance_m: expected a gap from 0 to half the tube's inner radius, m");
  if (s.sample_height_m >= s.tube_height_m) throw InputError("sample_height_m: must be below the tube height");
  if (s.fill_spacing_factor < 1.0) throw InputError("fill_spacing_factor: below 1 the filled rocks would overlap");
  if (s.max_fill_rounds < 1) throw InputError("max_fill_rounds: expected at least 1");
  if (s.peak_forces_N.empty()) throw InputError("peak forces: give at least one");
  for (double f : s.peak_forces_N)
    if (!(f > 0.0 && f <= kMaxPeakForce_N))
      throw InputError("peak force: expected a positive force up to 2 MN (2000 kN), in N; got " + std::to_string(f));
  pos(s.deposit_kv_N_m3, "deposit_kv_N_m3");
  if (!(s.deposit_friction_deg >= 0.0 && s.deposit_friction_deg < 90.0))
    throw InputError("deposit_friction_deg: expected an angle from 0 to below 90 degrees");
  if (!(s.deposit_damping >= 0.0 && s.deposit_damping < 1.0 && s.load_damping >= 0.0 && s.load_damping < 1.0))
    throw InputError("damping: expected factors from 0 to below 1");
  if (!(s.hold_s >= 0.0 && std::isfinite(s.hold_s))) throw InputError("hold_s: expected a non-negative time in s");
  if (s.cycles < 0) throw InputError("cycles: expected a non-negative number of cycles");
  if (!(s.cycle_low_fraction >= 0.0 && s.cycle_low_fraction < 1.0))
    throw InputError("cycle_low_fraction: expected a fraction of the peak from 0 to below 1");
  if (!(s.frame_stiffness_N_m >= 0.0 && std::isfinite(s.frame_stiffness_N_m)))
    throw InputError("frame_stiffness_N_m: expected a non-negative stiffness in N/m (0: rigid frame)");
  if (s.lab_speed_m_s && !(*s.lab_speed_m_s > 0.0 && std::isfinite(*s.lab_speed_m_s)))
    throw InputError("lab_speed_m_s: expected a positive crosshead speed in m/s");
  if (!(s.dt_safety > 0.0 && s.dt_safety <= 1.0)) throw InputError("dt_safety: expected a fraction in (0, 1]");
  if (!(s.inertia_floor >= 0.0 && s.inertia_floor <= 1.0))
    throw InputError("inertia_floor: expected a fraction of the starting time step in [0, 1] (0: off)");
  if (!(s.verlet_margin > 0.0 && s.verlet_margin <= 2.0))
    throw InputError("verlet_margin: expected a fraction of the smallest r_eq in (0, 2]");
  if (s.record_every < 1) throw InputError("record_every: expected a positive number of steps");
  validate_pair_values(s.rock.kv_N_m3, s.rock.ks_N_m, s.rock.friction_deg, "rock");
  validate_pair_values(s.steel.kv_N_m3, s.steel.ks_N_m, s.steel.friction_deg, "steel");
  if (!(s.rock.density_kg_m3 > 0.0 && std::isfinite(s.rock.density_kg_m3)))
    throw InputError("rock_density_kg_m3: expected a positive density in kg/m^3");
  validate(s.mechanisms);
}

config::Schema hummel_schema(HummelSettings& s) {
  using config::Range;
  config::Schema c("hummel");
  const Range pos = Range::positive(), nonneg = Range::non_negative();
  c.number("tube_corner_radius_m", &s.tube_corner_radius_m, "m", "decagon corners on this circle (as Yade's facetCylinder)", pos)
      .integer("tube_segments", &s.tube_segments, "sides of the prism tube", 3, 360)
      .number("tube_height_m", &s.tube_height_m, "m", "height of the tube (room for the fill rounds)", pos)
      .number("sample_height_m", &s.sample_height_m, "m", "rocks whose centroid is higher are removed (the seed)", pos)
      .number("plate_clearance_m", &s.plate_clearance_m, "m", "gap between the plate's sides and the tube", nonneg)
      .number("plate_thickness_m", &s.plate_thickness_m, "m", "thickness of the decagonal plate", pos)
      .number("fill_spacing_factor", &s.fill_spacing_factor, "1", "placed rocks' boxes are kept (factor - 1) x half the largest diameter apart",
              {1.0, 10.0})
      .number("fill_height_m", &s.fill_height_m, "m", "height of one fill round", pos)
      .integer("max_fill_rounds", &s.max_fill_rounds, "fill rounds at most", 1, 100)
      .number("settle_kinetic_J", &s.settle_kinetic_J, "J", "a round has settled when the kinetic energy is below this", pos)
      .number("settle_max_s", &s.settle_max_s, "s", "... or after this long", pos)
      .number("deposit_damping", &s.deposit_damping, "1", "Cundall damping while filling", Range::fraction())
      .number("deposit_friction_deg", &s.deposit_friction_deg, "degrees", "friction of every contact while filling", Range::angle())
      .number("deposit_kv_N_m3", &s.deposit_kv_N_m3, "N/m^3", "stiffness cap of every material while filling", pos)
      .seed("seed", &s.seed, "packing seed: rock order and rotations (the command line's --seed)")
      .number("plate_speed_m_s", &s.plate_speed_m_s, "m/s", "crosshead speed while loading and unloading", pos)
      .number("unload_speed_m_s", &s.unload_speed_m_s, "m/s", "crosshead speed while unloading (0: plate_speed_m_s)", nonneg)
      .number("load_damping", &s.load_damping, "1", "Cundall damping while loading", Range::fraction())
      .numbers("peak_forces_N", &s.peak_forces_N, "N", "peak forces, one loading each from the filled pack", {0.0, 2e6, true, false})
      .number("hold_s", &s.hold_s, "s", "hold each peak force this long before unloading (force servo)", nonneg)
      .integer("cycles", &s.cycles, "unload-reload cycles after the first peak", 0, 10000)
      .number("cycle_low_fraction", &s.cycle_low_fraction, "1", "cycles unload to this fraction of the peak", Range::fraction())
      .number("frame_stiffness_N_m", &s.frame_stiffness_N_m, "N/m",
              "press frame and platen stiffness in series with the plate (0: rigid); crosshead = plate + F / k", nonneg)
      .optional_number("lab_speed_m_s", &s.lab_speed_m_s, "m/s",
                       "the laboratory's crosshead speed the test stands for, the clock of rate-dependent laws (unset: 2 mm/min; "
                       "calibrate: measured from the recordings' time column)",
                       pos)
      .number("rock_density_kg_m3", &s.rock.density_kg_m3, "kg/m^3", "rock density", pos)
      .number("rock_kv_N_m3", &s.rock.kv_N_m3, "N/m^3", "rock's volumetric stiffness (pairs combine in series)", pos)
      .number("rock_ks_N_m", &s.rock.ks_N_m, "N/m", "rock's shear stiffness (in series)", nonneg)
      .number("rock_friction_deg", &s.rock.friction_deg, "degrees", "rock's friction angle (a pair takes the smaller)", Range::angle())
      .number("steel_kv_N_m3", &s.steel.kv_N_m3, "N/m^3", "steel's (tube, base, plate) volumetric stiffness", pos)
      .number("steel_ks_N_m", &s.steel.ks_N_m, "N/m", "steel's shear stiffness", nonneg)
      .number("steel_friction_deg", &s.steel.friction_deg, "degrees", "steel's friction angle", Range::angle())
      .optional_number("rock_steel_kv_N_m3", &s.rock_steel_kv_N_m3, "N/m^3",
                       "rock-steel pair stiffness instead of the series rule (unset: series)", pos)
      .optional_number("rock_steel_ks_N_m", &s.rock_steel_ks_N_m, "N/m", "rock-steel pair shear stiffness (unset: series)", nonneg)
      .optional_number("rock_steel_friction_deg", &s.rock_steel_friction_deg, "degrees",
                       "rock-steel (wall and plate) friction instead of the smaller of the two (unset)", Range::angle())
      .number("dt_safety", &s.dt_safety, "1", "fraction of the critical time step used", {0.0, 1.0, true, false})
      .number("inertia_floor", &s.inertia_floor, "1",
              "loading: no body may pull the time step below this fraction of the starting step; one that would has its "
              "inertia (not its weight) scaled, momentum kept (0: off)",
              {0.0, 1.0, false, false})
      .number("verlet_margin", &s.verlet_margin, "1",
              "broad phase's Verlet margin, a fraction of the smallest r_eq: larger rebuilds the candidate list less often "
              "and checks more candidates; results do not depend on it",
              {0.0, 2.0, true, false})
      .integer("record_every", &s.record_every, "steps between curve samples", 1, 1000000)
      .mechanisms(&s.mechanisms, true);
  return c;
}

void read_hummel_config(const std::string& path, HummelSettings& s) {
  const toml::table root = config::parse_toml_file(path);
  config::only_sections(root, {"hummel"}, path, "docs/config.md");
  config::CheckedTable t(config::subtable(root, "hummel", path), path, "hummel");
  hummel_schema(s).read(t);
  t.finish();
}

nlohmann::json to_json(const HummelSettings& s) {
  HummelSettings copy = s;
  nlohmann::json j = hummel_schema(copy).echo();
  j["units"] = "SI: m, kg, s, N; angles in degrees";
  j["tube_inner_radius_m"] = inner_radius(s);
  j["device_note"] = "not given by the seed: decagonal tube of facets, corners on a 150 mm circle (as Yade's facetCylinder)";
  j["deposit_note"] =
      "while filling, every contact has deposit_friction_deg and at most deposit_kv_N_m3, with the elastic normal law and "
      "no crushing; the trimmed pack settles again with the real materials";
  j["pair_rule"] = "k_v and k_s in series, the smaller friction angle; rock_steel_* replace it for rock-steel contacts";
  const EngineSettings e = hummel_engine(s, s.load_damping);
  j["time_step"] = {{"policy", "adapt: when the step exceeds the smallest critical step of the bodies on their current contacts "
                               "(checked every dt_check_every steps and after every break) it drops to dt_safety x that step; it "
                               "grows back when dt_safety x the critical step exceeds it by dt_grow_margin, never above "
                               "dt_safety x the a-priori step; while loading, never below inertia_floor x the starting step: "
                               "a body that would set a shorter one has its inertia (mass and moments for acceleration, not its "
                               "weight) raised, momentum kept (result.inertia_scaling says how many and how much)"},
                    {"dt_check_every", e.dt_check_every},
                    {"dt_grow_margin", e.dt_grow_margin}};
  j["press"] = {{"program", "load to each peak at plate_speed_m_s, hold hold_s, cycles unload-reload cycles, unload to zero force"},
                {"frame", s.frame_stiffness_N_m > 0.0 ? "a spring frame_stiffness_N_m between crosshead and plate; crosshead = plate + F / k"
                                                      : "rigid: crosshead travel = plate travel"},
                {"lab_speed_m_s", s.lab_speed()},
                {"lab_clock", std::string(s.lab_speed_m_s ? "lab_speed_m_s as given" : "lab_speed_m_s unset: the default 2 mm/min") +
                                  "; rate-dependent laws run on the laboratory's clock, plate_speed_m_s / lab_speed_m_s (unloading: "
                                  "unload_speed_m_s / lab_speed_m_s) laboratory seconds per simulated second"}};
  j["sieve_size"] = "intermediate side of the minimal-width box (as the generator)";
  j["sieve_series_mm"] = standard_sieves_mm();
  return j;
}

EngineSettings hummel_engine(const HummelSettings& s, double damping) {
  EngineSettings e;
  e.damping = damping;
  e.dt_safety = s.dt_safety;
  e.verlet_margin_rel = s.verlet_margin;
  return e;
}

EngineSettings hummel_load_engine(const HummelSettings& s) {
  EngineSettings e = hummel_engine(s, s.load_damping);
  e.inertia_floor = s.inertia_floor;
  return e;
}

}  // namespace ballast::sim
