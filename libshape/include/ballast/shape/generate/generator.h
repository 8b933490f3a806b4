// The Voronoi rock generator: nuclei -> periodic Voronoi cells -> form scaling -> uniform random
// rotation -> (optional) corner chipping -> sizing to the sieve interval -> validated ConvexPolyhedron.
//
// Per rock: the cell is centred on its centroid, scaled for form (form.h), rotated by a uniformly
// distributed rotation (random_rotation: Haar measure), chipped at its corners if asked (chipping.h),
// then scaled uniformly so that its sieve size
// (shape_stats/sieve_size.h, the Hummel PSD's definition) equals a target drawn uniformly in
// [sieve_lower_m, sieve_upper_m): the rock passes the upper sieve and is retained on the lower.
// Rejected and counted: cells with fewer than min_vertices vertices, slivers (minimal-width box
// S/L below min_thickness_ratio), meshes the kernel refuses, and (never expected) a rock whose
// recomputed sieve size falls outside the interval. Nuclei come in fixed-size batches from one
// mt19937_64 stream, so a seed gives the same rocks on every platform, and the first N rocks of a
// longer run are the N rocks of a shorter one.
#pragma once
#include <cstdint>
#include <nlohmann/json.hpp>
#include <vector>

#include "ballast/shape/convex_polyhedron.h"
#include "ballast/shape/generate/chipping.h"
#include "ballast/shape/generate/form.h"
#include "ballast/shape/io/shape_set.h"

namespace ballast::generate {

struct GeneratorSettings {
  long count = 0;        // rocks wanted; or
  double mass_kg = 0.0;  // total mass wanted (the last rock crosses it). Exactly one is > 0.
  double sieve_lower_m = 0.022, sieve_upper_m = 0.032;  // grading d/D
  FormSpec form;
  double hard_core_ratio = 0.6;  // minimum nucleus distance / mean spacing; 0 gives Poisson–Voronoi
  ChipSettings chips;            // corner chipping; off (mean count 0) by default
  double density_kg_m3 = 2700.0;
  int batch_nuclei = 4096;            // nuclei per periodic tessellation
  int min_vertices = 8;               // Eliáš/Yade reject cells with fewer
  double min_thickness_ratio = 0.15;  // S/L of the minimal-width box below this is a sliver
  std::uint64_t seed = 1;
};

// The most rocks one set may hold (every rock is held in memory, a few kB each, until the set is written).
inline constexpr long kMaxRocks = 10'000'000;
// The largest total mass asked for: what kMaxRocks rocks of the upper sieve size's cube weigh. A rock
// passes the upper sieve, so its mass is below that of such a cube times its elongation; the cap keeps
// the rock count near kMaxRocks whatever the grading.
double max_mass_kg(const GeneratorSettings& s);

// std::invalid_argument naming the parameter and what was expected (count and mass within the caps).
void validate_settings(const GeneratorSettings& s);
nlohmann::json to_json(const GeneratorSettings& s);

struct GeneratedRock {
  ConvexPolyhedron shape;  // centroid at the origin, metres
  FormDraw form;           // class and imposed aspect ratios
  int chips = 0;           // chips cut (chipping.h)
  double sieve_size_m = 0.0;
  double mass_kg = 0.0;
};

struct GeneratorReport {
  long batches = 0, cells_drawn = 0, accepted = 0;
  long rejected_too_few_vertices = 0, rejected_sliver = 0, rejected_invalid_mesh = 0, rejected_grading = 0;
  long equant = 0, flat = 0, elongated = 0;
  long chips = 0, chip_faces = 0;  // over accepted rocks: chips cut, and faces of theirs the rocks keep
  double total_mass_kg = 0.0;
  nlohmann::json to_json() const;
};

// Errors: std::invalid_argument for bad settings; GeometryError if almost every cell is rejected.
std::vector<GeneratedRock> generate_rocks(const GeneratorSettings& settings, GeneratorReport* report = nullptr);

// The rocks as a native shape set: names rock_000001..., per-rock attributes (form, imposed ratios,
// sieve_size_m, mass_kg), provenance {generator: settings, result: report}. created_utc is null:
// a generated set is a function of its settings alone, so the same seed gives a byte-identical file.
io::ShapeSet make_shape_set(const std::vector<GeneratedRock>& rocks, const GeneratorSettings& settings,
                            const GeneratorReport& report);

}  // namespace ballast::generate
