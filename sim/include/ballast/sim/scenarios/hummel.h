// The Hummel compression test (seed; docs/hummel.md): a decagonal steel tube of triangular facets on
// a base, filled with rocks by gravitational deposition in rounds, trimmed at the sample height,
// then loaded by a decagonal plate at constant speed to a peak force and unloaded to zero force,
// with crushing on. Every open parameter of the seed is a setting with a default, written into the
// results.
#pragma once
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "ballast/shape/io/shape_set.h"
#include "ballast/sim/crushing.h"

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
  // longer time step while filling (figures: docs/hummel.md).
  double deposit_friction_deg = 10.0;
  double deposit_kv_N_m3 = 1e10;
  std::uint64_t seed = 1;               // rock order and rotations
  // Loading.
  double plate_speed_m_s = 0.2;
  double load_damping = 0.8;
  std::vector<double> peak_forces_N = {30e3};  // the peer script's Fmax
  bool crushing = true;
  CrushSettings crush;
  // Materials (SI; pairs in series as Yade): rock and steel.
  Material rock{"rock", 2700.0, 2e11, 4e5, 30.96, true};
  Material steel{"steel", 7850.0, 2e11, 4e5, 30.96, false};
  double dt_safety = 0.5;
  int record_every = 20;
  bool vtk = true;
};

void validate(const HummelSettings& s);
nlohmann::json to_json(const HummelSettings& s);

// Fills the tube with `rocks` (cycled as needed; each with a uniform random rotation), deposits,
// trims and settles; writes DIR/pack.shapes.json and DIR/pack.txt (Yade textPolyhedra); returns the
// filled pack (rocks in world coordinates) and a summary of the filling.
io::ShapeSet fill_hummel(const std::vector<ConvexPolyhedron>& rocks, const HummelSettings& s, const std::string& dir,
                         nlohmann::json* summary);

// Loads a filled pack to each peak force in turn (each from the same filled pack) and writes, per
// peak, DIR/peak_<kN>kN/{force_displacement.csv, psd.csv, events.csv, summary.json, vtk/}, and
// DIR/report.html over all of them. Returns the summary of the series.
nlohmann::json load_hummel(const io::ShapeSet& pack, const HummelSettings& s, const std::string& dir,
                           const nlohmann::json& fill_summary);

}  // namespace ballast::sim
