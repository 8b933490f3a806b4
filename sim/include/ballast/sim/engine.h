// The step pipeline. One step runs its stages in order:
//
//   reset forces -> detect contacts (broad phase) -> contact law (narrow phase, forces per contact)
//   -> sum forces per body (+ gravity) -> [inserted stages: crushing, measurements, ...]
//   -> time-step check (every N steps) -> integrate (leap-frog, Cundall damping) -> advance clock
//
// A new mechanism (crushing, another contact law, a probe) is one Stage inserted by name; the
// engine does not know about it. Stages run every `every` steps. Results do not depend on the
// number of threads at all: contacts are computed independently and every body sums its contacts
// in a fixed order (by partner index), so the floating-point summation order is the same for any
// thread count.
#pragma once
#include <array>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "ballast/sim/world.h"

namespace ballast::sim {

enum class UnstablePolicy { adapt, warn, stop };

struct EngineSettings {
  Vec3 gravity_m_s2 = Vec3(0.0, 0.0, -9.81);
  double damping = 0.3;            // Cundall non-viscous damping factor, 0..1
  double dt_s = 0.0;               // 0: dt_safety x the a-priori critical step
  double dt_safety = 0.5;          // fraction of a critical step used when the step is chosen or adapted
  int dt_check_every = 50;         // steps between critical-step checks on the current contacts
  // adapt: above the contacts' critical step, the step drops to dt_safety x that step; it grows back
  // (up to the ceiling, see Simulation::dt_ceiling_s) when dt_safety x the critical step exceeds it
  // by dt_grow_margin, e.g. once a squeezed fragment is released.
  UnstablePolicy on_unstable = UnstablePolicy::adapt;
  double dt_grow_margin = 1.25;
  // Inertial mass scaling, as a fraction f of the step the run starts with (0: off). No body may pull
  // the step below f x that step: a body whose critical step (a-priori, or on its contacts at a check)
  // is shorter has its inertia -- mass and moments of inertia for acceleration, not its weight --
  // raised until its step is the floor, its momentum kept and the kinetic energy this removes booked
  // (EnergyLedger::inertia_scaling_J). Thin fragments pressed against their siblings are what it
  // scales in a crushing test; in a quasi-static test their inertia is negligible against the contact
  // forces, and docs/hummel.md measures that the curve does not change beyond the scatter between packs.
  double inertia_floor = 0.0;
  double verlet_margin_rel = 0.1;  // Verlet margin as a fraction of the smallest dynamic r_eq
  double blowup_factor = 100.0;    // stop when kinetic energy exceeds this x (initial energy + work in + 1 J·scale)
  // Stop when |total - initial| exceeds this fraction of the ledger's largest term: energy created or
  // lost by the integration, e.g. a rock that tunnels through a wall. 0: unchecked, the default of the
  // library: in the first steps of a sample placed in contact (the crush and Hummel tests) the ledger
  // does not close yet. Scenes check it (scene_engine_defaults).
  double max_energy_residual = 0.0;
  int threads = 0;                 // 0: OpenMP default
};

// The step's OpenMP loops. Each runs in parallel only above a size: below it, starting a team costs
// more than the loop takes. A Simulation records the largest team each loop ran with, so that a run
// (and a test of thread independence) can tell whether anything ran in parallel at all.
enum class ParallelLoop { contact_law, force_sum, integrate, crushing };
inline constexpr int kParallelLoops = 4;
inline constexpr int kParallelAboveBodies = 512;    // "sum forces", "integrate", "crushing": bodies
inline constexpr int kParallelAboveContacts = 256;  // "contact law": candidate contact pairs

struct ParallelLoopInfo {
  const char* stage;    // the stage whose loop it is
  const char* counted;  // what the threshold counts
  int parallel_above;   // the loop runs in parallel when the count exceeds this
};
const ParallelLoopInfo& parallel_loop_info(ParallelLoop loop);

// Per loop, the largest team it ran with: 0 it never ran, 1 it only ran serially.
struct ThreadUse {
  std::array<int, kParallelLoops> largest_team{};
  int operator[](ParallelLoop loop) const { return largest_team[static_cast<int>(loop)]; }
  int most() const;  // over all loops
};

class Simulation;

class Stage {
 public:
  virtual ~Stage() = default;
  virtual const char* name() const = 0;
  virtual void run(Simulation& sim) = 0;
  int every = 1;
};

// Where the run stands after a step; abnormal states stop the run (after a checkpoint).
struct StepReport {
  bool ok = true;
  std::string problem;  // one line, when !ok
};

class Simulation {
 public:
  Simulation(World world, EngineSettings settings);
  ~Simulation();
  World& world() { return world_; }
  const World& world() const { return world_; }
  const EngineSettings& settings() const { return settings_; }

  // Inserts a stage before the stage named `before` ("integrate", "time-step check", ...).
  void insert_before(const std::string& before, std::unique_ptr<Stage> stage);
  void append(std::unique_ptr<Stage> stage);
  std::vector<std::string> stage_names() const;
  Stage* find_stage(const std::string& name);

  // Runs one step. Throws SimError on an abnormal state (NaN, energy blow-up, unstable step under
  // the `stop` policy) — the caller writes a checkpoint first: the state is the one before the step.
  void step();
  // The a-priori critical time step: min over dynamic bodies of 2 sqrt(m / (k_v A + k_s)) (m the inertial
  // mass: scaled by an inertia floor) with
  // A = (4/3) pi r_eq^2 (more than any cross-section of the rock) and the stiffest pair law of its
  // material; with k_s small, twice Yade's estimate sqrt(rho r_eq / k_v). Infinite without bodies.
  double a_priori_dt() const;
  double a_priori_dt(const Body& b) const;  // the same bound for one dynamic body
  // With a floor (EngineSettings::inertia_floor): raises the inertia of every body whose a-priori
  // step is below it (run when bodies change, e.g. fragments born).
  void raise_inertia_to_floor();
  // Critical step from the current contacts: min over bodies of 2 / ω_max, ω_max the fastest mode of the
  // body (translation and rotation coupled) on the stiffness of its contacts (see time_step.cpp).
  double contact_dt() const { return contact_dt_s; }
  int real_contacts() const;
  // Messages about adapted/unsafe time steps (one line each), collected for the run's summary.
  std::vector<std::string>& notices() { return notices_; }
  const std::vector<std::string>& notices() const { return notices_; }
  // Every pipeline stage asks for a rebuild of the contact list through this.
  void request_contact_rebuild() { ++world_.topology_version; }
  // The next step estimates contact areas and checks the critical time step (e.g. after a break:
  // small fragments in deep contacts are much stiffer for their mass than their parent).
  void request_time_step_check() { world_.time_step_check_pending = true; }
  void update_energy();  // recomputes the stored energies of the ledger from the current state
  // The largest team each parallel loop ran with since this Simulation was made.
  const ThreadUse& thread_use() const { return thread_use_; }
  // Called from inside a parallel loop by the thread that runs its first iteration (serial runs too):
  // records the size of the team running it.
  void note_team(ParallelLoop loop);

  // Shared between the stages of a step:
  double contact_dt_s = std::numeric_limits<double>::infinity();  // last critical-step estimate
  // The largest step an adapted step may grow back to: the set dt_s, or dt_safety x the a-priori
  // critical step of the current bodies (recomputed whenever bodies change).
  double dt_ceiling_s = std::numeric_limits<double>::infinity();
  bool estimate_areas = false;  // the contact law estimates contact areas this step (check steps)

 private:
  std::vector<std::string> notices_;
  ThreadUse thread_use_;
  std::uint64_t dt_checked_version_ = ~0ull;
  World world_;
  EngineSettings settings_;
  std::vector<std::unique_ptr<Stage>> stages_;
};

}  // namespace ballast::sim
