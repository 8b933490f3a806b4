// Scene files (TOML, docs/scene.md): every table and key, the walls and the bodies they place. A scene's
// file names resolve beside it, so a cube (cube.off) waits in the scratch folder for the seeds' bodies.
#include <fstream>

#include "ballast/sim/scene.h"
#include "fuzz_sim_support.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const bool cube_written = [] {
    std::ofstream(ballast::fuzz::scratch_dir() + "/cube.off")
        << "OFF\n8 6 12\n0 0 0\n0.01 0 0\n0 0.01 0\n0.01 0.01 0\n0 0 0.01\n0.01 0 0.01\n0 0.01 0.01\n0.01 0.01 0.01\n"
           "4 0 4 6 2\n4 1 3 7 5\n4 0 1 5 4\n4 2 6 7 3\n4 0 2 3 1\n4 4 5 7 6\n";
    return true;
  }();
  (void)cube_written;
  const std::string path = ballast::fuzz::as_file(data, size, "toml");
  ballast::fuzz::only_input_errors([&] { ballast::sim::read_scene(path); });
  return 0;
}
