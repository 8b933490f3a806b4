// A scene: everything `ballast simulate` needs, read from a documented TOML file (docs/scene.md).
// Every value used — given or default — is echoed into the run's summary.json.
#pragma once
#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>

#include <optional>

#include "ballast/sim/config/schema.h"
#include "ballast/sim/engine.h"
#include "ballast/sim/mechanisms/catalogue.h"
#include "ballast/sim/walls.h"

namespace ballast::sim {

struct EndCondition {
  std::int64_t steps = 0;           // total steps from the start (a restart continues the count)
  double end_time_s = 0.0;          // simulated time at which to stop (0: unused)
  double kinetic_below_J = -1.0;    // stop once the kinetic energy falls below this (< 0: unused)
  std::int64_t min_steps = 0;       // ... but not before this many steps
};

struct OutputSettings {
  int probe_every = 100;       // steps between rows of probes.csv
  int vtk_every = 0;           // steps between VTK frames (0: first and last frame only)
  int checkpoint_every = 0;    // steps between checkpoints (0: only at the end and before an abnormal stop)
  bool vtk = true;             // write the VTK series at all
};

// A scene's engine defaults: the library's, with the energy-balance check on (docs/scene.md).
inline EngineSettings scene_engine_defaults() {
  EngineSettings s;
  s.max_energy_residual = 0.2;
  return s;
}

struct Scene {
  std::string path;
  World world;
  EngineSettings engine = scene_engine_defaults();
  EndCondition end;
  OutputSettings output;
  MechanismSettings mechanisms;       // [mechanisms]: normal law, rolling, crushing (off by default)
  double max_initial_overlap = 0.01;  // of the smaller body's volume; beyond it the scene is refused
  nlohmann::json echo;                 // every setting used, with units
};

// Reads and validates a scene. Errors: InputError "<file>:<line>: <key>: <what was expected>".
Scene read_scene(const std::string& path);

// The keys of a scene's [engine], [run], [output] and [mechanisms] tables (docs/config.md).
config::Schema engine_schema(EngineSettings& s, std::optional<double>& dt, std::string& on_unstable);
config::Schema run_schema(EndCondition& e, double& max_initial_overlap);
config::Schema output_schema(OutputSettings& o);
config::Schema scene_mechanisms_schema(MechanismSettings& m);

// Builds the bodies of a pack or shape file into `world` (world coordinates kept): Yade
// textPolyhedra (.txt), native .shapes.json, .off/.obj/.stl. Returns how many were added.
int add_bodies_from_file(World& world, const std::string& file, int material, BodyKind kind, const Vec3& translate,
                         const Vec3& velocity, const Vec3& angular_velocity);

// Adds fixed facet bodies (solids behind each facet) of `material`.
void add_wall_facets(World& world, const std::vector<Facet>& facets, int material, double thickness_m);

}  // namespace ballast::sim
