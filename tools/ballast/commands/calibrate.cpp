// `ballast calibrate RECORDING... --config calib.toml --out DIR`: fits the simulator's parameters to
// laboratory recordings (sim/include/ballast/sim/calibrate/campaign.h; docs/calibrate.md).
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <thread>

#include "../commands.h"
#include "ballast/shape/io/output_set.h"
#include "ballast/campaign/journal.h"
#include "ballast/campaign/packs.h"
#include "ballast/campaign/runners.h"
#include "ballast/output/calibration_output.h"
#include "ballast/sim/calibrate/campaign.h"

namespace fs = std::filesystem;

namespace ballast::cli {

namespace {

std::string minutes(double s) {
  char b[32];
  if (s < 90)
    std::snprintf(b, sizeof b, "%.0f s", s);
  else
    std::snprintf(b, sizeof b, "%.1f min", s / 60.0);
  return b;
}

int run(Args& args) {
  const auto config = args.value("config");
  auto out = args.value("out");
  const auto resume_dir = args.value("resume");
  const long threads_opt = args.integer("threads", 0);
  const bool quiet = args.flag("quiet");
  args.finish();
  if (!config) throw CliError("--config calib.toml is required (docs/calibrate.md)");
  if (resume_dir && out && fs::path(*resume_dir) != fs::path(*out))
    throw CliError("--resume DIR continues the campaign in DIR: give --out DIR as the same folder, or leave it out");
  if (!out) out = resume_dir;
  if (!out) throw CliError("--out DIR is required");
  if (threads_opt < 0 || threads_opt > 4096) throw CliError("--threads: expected 0 (every core) to 4096");
  const bool resume = resume_dir.has_value();
  if (!resume) io::check_output_dir(*out);

  campaign::MpiSession mpi(nullptr, nullptr);
  sim::CalibrationProblem p = sim::read_calibration(*config, args.positionals());
  const std::string dir = *out;
  const std::string pack_dir = p.pack_cache.empty() ? dir + "/packs" : p.pack_cache;
  campaign::PackStore packs(p, pack_dir);
  const campaign::TaskFunction task = campaign::evaluation_task(p, packs);
  if (mpi.active() && mpi.rank() > 0) {
    mpi.serve(task);
    return 0;
  }
  fs::create_directories(dir);
  campaign::Journal journal(dir + "/journal.jsonl", p.fingerprint(), resume);
  const int cores = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  const int threads = threads_opt > 0 ? static_cast<int>(threads_opt) : p.threads > 0 ? p.threads : mpi.active() ? 1 : cores;
  sim::TaskRunner inner = mpi.active() ? mpi.runner(threads, task) : campaign::local_runner(threads, task);
  sim::TaskRunner runner = campaign::journaled(journal, inner);
  std::printf("calibrate: %zu recording(s), %zu parameter(s), %zu runs planned (seeds", p.recordings.size(),
              p.parameters.size(), sim::campaign_runs(p));
  for (auto s : p.seeds) std::printf(" %llu", static_cast<unsigned long long>(s));
  std::printf(" for every point; %zu scatter packs)", p.scatter_seeds.size());
  if (mpi.active())
    std::printf(" on %d MPI ranks (%d thread(s) on rank 0)\n", mpi.size(), threads);
  else
    std::printf(" on %d thread(s)\n", threads);
  std::printf("calibrate: laboratory crosshead speed %.4g mm/min, the clock of rate-dependent laws (%s)\n",
              6e4 * p.settings.lab_speed(), p.config_echo["lab_speed"].value("from", "the default").c_str());
  if (resume) std::printf("calibrate: resuming from %s (%zu runs in the journal)\n", (dir + "/journal.jsonl").c_str(), journal.size());
  std::fflush(stdout);
  const auto t0 = std::chrono::steady_clock::now();
  const sim::CampaignResult r = sim::run_campaign(p, runner, [&](const sim::CampaignProgress& pr) {
    if (quiet) return;
    std::printf("calibrate: [%s] run %zu/%zu, best chi2/dof %.3g, %s elapsed, ETA %s\n", pr.stage.c_str(), pr.runs_done,
                pr.runs_total, pr.best_chi2_per_dof, minutes(pr.elapsed_s).c_str(), minutes(pr.eta_s).c_str());
    std::fflush(stdout);
  });
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  mpi.stop();
  const nlohmann::json timing = {{"wall_s", wall},
                                 {"runs_from_journal", journal.replayed()},
                                 {"torn_journal_lines_dropped", journal.torn_lines()},
                                 {"mpi_ranks", mpi.size()},
                                 {"threads_rank0", threads}};
  output::write_calibration_outputs(dir, p, r, BALLAST_VERSION, timing);
  for (const auto& e : r.parameters)
    std::printf("%s = %.4g  (95 %%: %.4g .. %.4g)%s\n", e.key.c_str(), e.best, e.lo95, e.hi95,
                e.determined ? "" : "  UNDETERMINED by the data");
  if (r.misfit.contains("total"))
    std::printf("misfit at the best fit: chi2/dof %.3g (dof %.0f, p %.3g)\n", r.misfit["total"]["chi2_per_dof"].get<double>(),
                r.misfit["total"]["dof"].get<double>(), r.misfit["total"]["p_value"].get<double>());
  for (const auto& n : r.notices) std::printf("notice: %s\n", n.c_str());
  std::printf("wrote %s/calibration.json, evaluations.csv, best/, report.html (%s)\n", dir.c_str(), minutes(wall).c_str());
  return 0;
}

}  // namespace

const Command kCalibrate{
    "calibrate", "fit the simulator's parameters to laboratory recordings, with 95 % intervals (threads, MPI)",
    "usage: ballast calibrate RECORDING... --config calib.toml --out DIR [--resume DIR] [--threads N]\n"
    "       mpirun -np N ballast calibrate RECORDING... --config calib.toml --out DIR\n"
    "\n"
    "Fits the free parameters of calib.toml ([[parameter]] key, min, max, scale) so that the scenario's\n"
    "curves match the recordings (CSV of a press: displacement and force columns with units in the\n"
    "header, ',' ';' or tab, '#' comments). Every point of the search runs the same packing seeds\n"
    "(packs filled once, kept in DIR/packs); the scatter between packs, measured on extra packs, and the\n"
    "recordings' own noise are the scale of the misfit. docs/calibrate.md describes every key.\n"
    "  --config FILE   the calibration (required): [calibration], [scenario], [[recording]],\n"
    "                  [[parameter]], [objective]\n"
    "  --out DIR       where the results go; DIR/journal.jsonl records every finished run\n"
    "  --resume DIR    continue an interrupted campaign in DIR (runs in its journal are not rerun;\n"
    "                  the result is the same as an uninterrupted campaign's)\n"
    "  --threads N     runs at once on this machine (0: every core; 1 per rank under mpirun)\n"
    "  --quiet         no progress line per run\n"
    "Under mpirun rank 0 runs the search and hands runs to the other ranks; the result is the same as a\n"
    "serial campaign's. Writes DIR/calibration.json, evaluations.csv, best/, report.html.\n"
    "Exit code 2: bad input (config, recording, a journal of another campaign); 1: a failure while running.\n",
    run,
    {"quiet"}};

}  // namespace ballast::cli
