// `ballast simulate SCENE --out DIR`: runs a DEM scene (sim/, docs/scene.md) and writes its outputs.
#include <cstdio>

#include "../commands.h"
#include "ballast/sim/run_scene.h"
#include "ballast/sim/sim_error.h"

namespace ballast::cli {
namespace {

int run(Args& args) {
  sim::RunOptions opt;
  opt.out_dir = args.value_or("out", "");
  opt.restart = args.value_or("restart", "");
  const long threads = args.integer("threads", 0);
  const auto steps = args.value("steps");
  opt.progress = !args.flag("quiet");
  args.finish();
  if (args.positionals().size() != 1) throw CliError("expected one scene file (see --help)");
  if (opt.out_dir.empty()) throw CliError("--out DIR is required");
  if (threads < 0 || threads > 1024) throw CliError("--threads: expected a thread count from 0 (default) to 1024");
  opt.threads = static_cast<int>(threads);
  if (steps) {
    opt.steps = parse_integer(*steps, "--steps");
    if (opt.steps <= 0) throw CliError("--steps: expected a positive number of steps, got " + *steps);
  }
  nlohmann::json summary;
  try {
    summary = sim::run_scene(sim::read_scene(args.positionals()[0]), opt);
  } catch (const sim::RunStopped& e) {
    throw std::runtime_error(e.what());  // exit code 1: the run failed, its state is saved
  } catch (const sim::SimError& e) {
    throw CliError(e.what());  // exit code 2: the scene or a setting is wrong
  }
  std::printf("%s: %lld particles, %lld steps in %.2f s (%.1f steps/s, %d threads), mean real contacts %.1f\n",
              opt.out_dir.c_str(), static_cast<long long>(summary["particles"].get<long long>()),
              static_cast<long long>(summary["steps"].get<long long>()), summary["wall_s"].get<double>(),
              summary["steps_per_s"].get<double>(), summary["threads"].get<int>(),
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
    "                  mean real contacts, energy ledger and balance, time-step notices\n"
    "  probes.csv      every output.probe_every steps: kinetic energy, real contacts, force on the walls\n"
    "                  and on each driven body (N, exerted by the rocks), driven body height\n"
    "  vtk/            bodies.pvd and contacts.pvd series (.vtp frames) and walls.vtp for ParaView\n"
    "  checkpoint.bin  the final state; also every output.checkpoint_every steps and before any\n"
    "                  abnormal stop (NaN, energy blow-up)\n"
    "\n"
    "  --restart CKPT  continue from a checkpoint (bit for bit the same as the uninterrupted run)\n"
    "  --threads N     OpenMP threads (default: the scene's engine.threads, else all cores); results\n"
    "                  do not depend on it\n"
    "  --steps N       run to N total steps instead of the scene's end condition\n"
    "  --quiet         no progress line (it is only shown on a terminal anyway)\n"
    "Units SI. Exit code 2: bad scene or setting; 1: the run stopped abnormally (state saved).\n",
    run,
    {"quiet"}};

}  // namespace ballast::cli
