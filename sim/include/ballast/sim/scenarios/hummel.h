// The Hummel compression test (seed; docs/hummel.md): a decagonal steel tube of triangular facets on
// a base, filled with rocks by gravitational deposition in rounds, trimmed at the sample height,
// then loaded by a decagonal plate through a press program (plate controller) to each peak force and
// unloaded to zero force, with crushing on. Every open parameter of the seed is a setting with a
// default, echoed into the results. The functions return their results in memory; files, plots and
// reports are written by the command line's output layer (tools/output/).
#pragma once
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "ballast/shape/io/shape_set.h"
#include "ballast/sim/config/schema.h"
#include "ballast/sim/material.h"
#include "ballast/sim/mechanisms/catalogue.h"
#include "ballast/sim/scenarios/load_test.h"
#include "ballast/sim/scenarios/psd.h"

namespace ballast::sim {

struct HummelSettings {
  // Device (not given by the seed; defaults from the closest documented relative, docs/hummel.md).
  double tube_corner_radius_m = 0.075;  // decagon corners on a 150 mm circle (Yade's facetCylinder)
  int tube_segments = 10;
  double tube_height_m = 0.6;           // tall enough to hold the fill rounds
  double sample_height_m = 0.150;       // rocks whose centroid is higher are removed (seed)
  double plate_clearance_m = 0.004;     // gap between the plate's sides and the tube
  double plate_thickness_m = 0.02;
  // Filling.
  double fill_spacing_factor = 1.05;    // lattice spacing = this x the largest rock diameter
  double fill_height_m = 0.3;           // height of one fill round's lattice
  int max_fill_rounds = 6;
  double settle_kinetic_J = 1e-4;       // a round has settled when the kinetic energy falls below this
  double settle_max_s = 1.5;            // ... or after this long
  double deposit_damping = 0.3;
  // While the tube is filled every contact has this friction angle and at most this stiffness (per
  // material, in series as always); the trimmed pack then settles again with the real materials.
  // Low friction gives a denser pack, as tapping a real sample does, and the softer contacts allow a
  // longer time step while filling (figures: docs/hummel.md). The pack is prepared with the elastic
  // normal law and without crushing: the mechanisms act from the loading on.
  double deposit_friction_deg = 10.0;
  double deposit_kv_N_m3 = 1e10;
  std::uint64_t seed = 1;               // rock order and rotations
  // Loading: the press program (control/plate_controller.h) for each peak force.
  double plate_speed_m_s = 0.2;
  // Unloading is mostly elastic recovery: twice the loading speed changes the unloading branch by
  // 0.1-0.2 mm and saves a quarter of the steps (docs/hummel.md). 0: the loading speed.
  double unload_speed_m_s = 0.4;
  double load_damping = 0.8;
  std::vector<double> peak_forces_N = {30e3};  // the peer script's Fmax
  double hold_s = 0.0;                  // hold each peak force this long before unloading
  int cycles = 0;                       // unload-reload cycles between cycle_low_fraction x peak and the peak
  double cycle_low_fraction = 0.1;
  double frame_stiffness_N_m = 0.0;     // press frame and platen compliance in series with the plate (0: rigid)
  // The laboratory's crosshead speed the simulated test stands for (m/s): the clock of rate-dependent
  // laws (a viscous normal law) runs plate_speed_m_s / lab_speed laboratory seconds per simulated
  // second. Unset: kDefaultLabSpeed_m_s; calibrate measures it from the recordings' time column.
  std::optional<double> lab_speed_m_s;
  static constexpr double kDefaultLabSpeed_m_s = 2e-3 / 60.0;  // 2 mm/min (assumed: 400 kN in about 10 min)
  double lab_speed() const { return lab_speed_m_s.value_or(kDefaultLabSpeed_m_s); }
  MechanismSettings mechanisms = [] {
    MechanismSettings m;
    m.crushing = true;
    return m;
  }();
  // Materials (SI; pairs in series as Yade): rock and steel, and optionally an explicit rock–steel
  // pair law (wall and plate contacts) instead of the series rule.
  Material rock{"rock", 2700.0, 2e11, 4e5, 30.96, true};
  Material steel{"steel", 7850.0, 2e11, 4e5, 30.96, false};
  std::optional<double> rock_steel_kv_N_m3, rock_steel_ks_N_m, rock_steel_friction_deg;
  double dt_safety = 0.5;
  // Loading only: no body may pull the step below this fraction of the step the loading starts with;
  // one that would has its inertia scaled (EngineSettings::inertia_floor; 0: off).
  double inertia_floor = 1.0;
  // The broad phase's Verlet margin, a fraction of the smallest r_eq (EngineSettings::verlet_margin_rel).
  // Results do not depend on it; after breaks the smallest fragments set it, and the library's 0.1
  // rebuilt the candidate list every third step of a heavily crushing loading (docs/hummel.md "Speed").
  double verlet_margin = 0.5;
  int record_every = 20;
};

void validate(const HummelSettings& s);
// Every setting with its value, units in the key names, mechanisms as chosen (summary.json).
nlohmann::json to_json(const HummelSettings& s);
// The keys of a [hummel] config table, bound to `s` (docs/config.md).
config::Schema hummel_schema(HummelSettings& s);
// Reads the [hummel] table of a TOML file into `s` (InputError "file:line: hummel.key: ...").
void read_hummel_config(const std::string& path, HummelSettings& s);

struct HummelPack {
  io::ShapeSet pack;       // rocks in world coordinates, exactly as a .shapes.json of them reads back
  nlohmann::json filling;  // rounds, rocks placed and kept, porosity, steps, time steps, wall time
};

// Fills the tube with `rocks` (cycled as needed; each with a uniform random rotation from s.seed),
// deposits, trims and settles: settle_hummel(deposit_hummel(rocks, s).pack, s).
HummelPack fill_hummel(const std::vector<ConvexPolyhedron>& rocks, const HummelSettings& s, const Observers& observers = {});
// The filling up to the trim: placement in rounds and deposition with the deposit materials
// (deposit_friction_deg, k_v at most deposit_kv_N_m3, no mechanism), then every rock whose centroid is
// above the sample height removed. What the pack becomes depends on the materials only from here on.
HummelPack deposit_hummel(const std::vector<ConvexPolyhedron>& rocks, const HummelSettings& s, const Observers& observers = {});
// The last settling of a trimmed deposit with s's rock and steel materials (stiffer, rougher than
// while filling): the pack a test loads. Deterministic: the same deposit and settings give the same
// pack bit for bit, whether the deposit is in memory or read back from its .shapes.json.
HummelPack settle_hummel(const io::ShapeSet& deposit, const HummelSettings& s, const Observers& observers = {});

struct HummelPeakResult {
  double peak_target_N = 0.0;
  LoadTestResult test;
  Psd psd_before, psd_after;
  int rocks_before = 0, rocks_after = 0;
  double mass_before_kg = 0.0, mass_after_kg = 0.0;
};

struct HummelResult {
  std::vector<HummelPeakResult> peaks;  // in the order of s.peak_forces_N
  // An observer ended a loading early (RunObserver::stop): that peak's result says where, and the
  // peaks its loading had not reached yet are left empty.
  bool stopped = false;
};

// Loads the filled pack to each peak force in turn, each from the same filled pack. Throws InputError
// when a peak cannot be reached before the plate meets the base.
HummelResult run_hummel(const io::ShapeSet& pack, const HummelSettings& s, const Observers& observers = {});
// The same results with one loading: the pack is loaded to the highest peak, and the unloading from
// each lower peak branches off it where that peak is reached (a copy of the simulation continues
// there) — the loading branch up to a peak is the same for every higher peak. Observers see the main
// loading ("load to F kN") and each branch ("unload from F kN") as stages.
HummelResult run_hummel_shared(const io::ShapeSet& pack, const HummelSettings& s, const Observers& observers = {});

// The world of the test: the tube and base of steel, the pack of rock, and the plate 1 mm above the
// highest rock (returned id), with the settings' materials, pair law and contact model.
World hummel_world(const io::ShapeSet& pack, const HummelSettings& s, std::int64_t* plate_id);
EngineSettings hummel_engine(const HummelSettings& s, double damping);
// The loading's engine: load_damping and the inertia floor (filling runs without one).
EngineSettings hummel_load_engine(const HummelSettings& s);

}  // namespace ballast::sim
