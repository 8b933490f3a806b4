// `ballast simulate SCENE --out DIR`: runs a DEM scene (sim/, docs/scene.md) and writes its outputs.
#include <cstdio>

#include "../commands.h"
#include "ballast/output/scene_outputs.h"
#include "ballast/sim/checkpoint.h"
#include "ballast/shape/io/output_set.h"
#include "ballast/sim/run/run_scene.h"
#include "ballast/sim/sim_error.h"

namespace ballast::cli {
namespace {

int run(Args& args) {
  const std::string out = args.value_or("out", "");
  const std::string restart = args.value_or("restart", "");
  const long threads = args.integer("threads", 0);
  const auto steps_text = args.value("steps");
  const bool progress = !args.flag("quiet");
  args.finish();
  if (args.positionals().size() != 1) throw CliError("expected one scene file (see --help)");
  if (out.empty()) throw CliError("--out DIR is required");
  io::check_output_dir(out);
  if (threads < 0 || threads > 1024) throw CliError("--threads: expected a thread count from 0 (default) to 1024");
  std::int64_t steps = -1;
  if (steps_text) {
    steps = parse_integer(*steps_text, "--steps");
    if (steps <= 0) throw CliError("--steps: expected a positive number of steps, got " + *steps_text);
  }
  sim::Scene scene = sim::read_scene(args.positionals()[0]);
  if (threads > 0) scene.engine.threads = static_cast<int>(threads);
  sim::World world = restart.empty() ? std::move(scene.world) : sim::read_checkpoint(restart, sim::scene_fingerprint(scene));
  output::SceneOutputs outputs(scene, out, restart, progress);
  try {
    sim::run_scene(scene, std::move(world), !restart.empty(), steps, {&outputs});
  } catch (const sim::RunError& e) {
    throw sim::RunError(std::string(e.what()) + " (state saved in " + out + "/checkpoint.bin)");
  }
  const nlohmann::json& summary = outputs.summary();
  std::printf(
      "%s: %lld particles, %lld steps in %.2f s (%.1f steps/s, %d of %d threads used), mean real contacts %.1f\n",
      out.c_str(), static_cast<long long>(summary["particles"].get<long long>()),
      static_cast<long long>(summary["steps"].get<long long>()), summary["wall_s"].get<double>(),
      summary["steps_per_s"].get<double>(), summary["threads"].get<int>(), summary["threads_available"].get<int>(),
      summary["mean_real_contacts"].get<double>());
  std::printf("energy balance residual %.2e of the largest term; dt %.3g s (a-priori critical %.3g s)\n",
              summary["energy_J"]["balance_residual_relative"].get<double>(), summary["dt_s"]["final"].get<double>(),
              summary["dt_s"]["a_priori_critical"].get<double>());
  for (const auto& n : summary["notices"]) std::printf("notice: %s\n", n.get<std::string>().c_str());
  return 0;
}

}  // namespace

const Command kSimulate{
    "simulate", "run a DEM scene of convex polyhedra (volumetric contact law)",
    "usage: ballast simulate SCENE.toml --out DIR [--restart CHECKPOINT] [--threads N] [--steps N] [--quiet]\n"
    "\n"
    "Runs the scene (materials, walls, bodies or pack files, engine settings, end condition, outputs;\n"
    "see docs/scene.md) with Elias' volumetric contact law and writes to DIR:\n"
    "  summary.json    every setting used (defaults included), particles, steps, wall_s, steps_per_s,\n"
    "                  mean real contacts, energy ledger and balance, time-step notices; threads: the\n"
    "                  most any parallel loop ran with (parallel_loops: per loop, and the size above\n"
    "                  which it runs in parallel; smaller runs are serial)\n"
    "  probes.csv      every output.probe_every steps: kinetic energy, real contacts, force on the walls\n"
    "                  and on each driven body (N, exerted by the rocks), driven body height\n"
    "  vtk/            bodies.pvd and contacts.pvd series (.vtp frames) and walls.vtp for ParaView\n"
    "  checkpoint.bin  the final state; also every output.checkpoint_every steps and before any\n"
    "                  abnormal stop (NaN, energy blow-up)\n"
    "\n"
    "  --restart CKPT  continue from a checkpoint (bit for bit the same as the uninterrupted run); a\n"
    "                  damaged checkpoint or one of another scene is refused; into the same DIR,\n"
    "                  probes.csv keeps its rows up to the checkpoint's step and goes on from there\n"
    "  --threads N     OpenMP threads (default: the scene's engine.threads, else all cores); results\n"
    "                  do not depend on it\n"
    "  --steps N       run to N total steps instead of the scene's end condition\n"
    "  --quiet         no progress line (it is only shown on a terminal anyway)\n"
    "Units SI. Exit code 2: bad scene or setting; 1: the run stopped abnormally (state saved).\n",
    run,
    {"quiet"}};

}  // namespace ballast::cli
