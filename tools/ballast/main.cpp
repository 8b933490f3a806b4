// `ballast`: one executable, git-style subcommands. Every failure is one line on stderr and a
// non-zero exit code: 2 for bad usage or input, 1 for a failure while working.
#include <unistd.h>

#include <cstdlib>
#include <cstring>
#include <iostream>
#include <new>

#include "commands.h"
#include "ballast/shape/io/io_error.h"
#include "ballast/shape/types.h"
#include "ballast/sim/sim_error.h"

namespace {

using ballast::cli::Command;

const Command* const kCommands[] = {&ballast::cli::kInfo, &ballast::cli::kExport, &ballast::cli::kMakeScans, &ballast::cli::kConvert, &ballast::cli::kGenerate, &ballast::cli::kStats, &ballast::cli::kCompare, &ballast::cli::kSimulate, &ballast::cli::kCrushTest, &ballast::cli::kHummel, &ballast::cli::kMakeRecording, &ballast::cli::kCalibrate, &ballast::cli::kDiagnose, &ballast::cli::kReportIndex, &ballast::cli::kConfigKeys};

void print_overview(std::ostream& os) {
  os << "ballast " << BALLAST_VERSION
     << ": scanned and generated ballast rocks as convex polyhedra, and the DEM tests that use them.\n\n"
        "usage: ballast <command> [options]    ballast <command> --help    ballast --version\n\ncommands:\n";
  for (const Command* c : kCommands) {
    os << "  " << c->name;
    for (size_t i = std::strlen(c->name); i < 16; ++i) os << ' ';
    os << c->summary << "\n";
  }
  os << "\nUnits are SI (metres, kilograms, seconds, newtons) unless an option says otherwise.\n";
}

}  // namespace

int main(int argc, char** argv) {
  // OpenMP threads that finish their share of a loop spin at the barrier by default (libgomp). When
  // other processes share the cores (CI running two tests at once, a busy workstation), the spinning
  // thread holds the core its partner needs: on the 2-core VM under load the Yade peer pack ran at
  // 49 steps/s with 2 threads against 560 with passive waiting. libgomp reads its wait policy only at
  // start-up, so unless the user set one, ballast restarts itself once with OMP_WAIT_POLICY=PASSIVE.
  if (!std::getenv("OMP_WAIT_POLICY") && !std::getenv("GOMP_SPINCOUNT")) {
    setenv("OMP_WAIT_POLICY", "PASSIVE", 1);
    execv("/proc/self/exe", argv);  // only returns on failure: carry on with the default policy
  }
  if (argc < 2) {
    print_overview(std::cerr);
    return 2;
  }
  const std::string name = argv[1];
  if (name == "--help" || name == "-h" || name == "help") {
    print_overview(std::cout);
    return 0;
  }
  if (name == "--version" || name == "version") {
    std::cout << "ballast " << BALLAST_VERSION << "\n";
    return 0;
  }
  const Command* command = nullptr;
  for (const Command* c : kCommands)
    if (name == c->name) command = c;
  if (!command) {
    std::cerr << "ballast: unknown command '" << name << "' (see ballast --help)\n";
    return 2;
  }
  // Bad usage or input: one printable line, exit 2 (README).
  const auto refuse = [&](const std::exception& e) {
    std::cerr << "ballast " << name << ": " << ballast::io::printable(e.what()) << "\n";
    return 2;
  };
  try {
    ballast::cli::Args args(std::vector<std::string>(argv + 2, argv + argc), command->flags);
    if (args.help_requested()) {
      std::cout << command->usage;
      return 0;
    }
    return command->run(args);
  } catch (const ballast::cli::CliError& e) {
    return refuse(e);
  } catch (const ballast::sim::InputError& e) {
    return refuse(e);
  } catch (const ballast::io::IoError& e) {
    return refuse(e);
  } catch (const ballast::GeometryError& e) {
    return refuse(e);
  } catch (const std::bad_alloc&) {
    std::cerr << "ballast " << name << ": out of memory (an input or a setting too large for this machine)\n";
    return 1;
  } catch (const std::exception& e) {
    std::cerr << "ballast " << name << ": " << ballast::io::printable(e.what()) << "\n";
    return 1;
  }
}
