// `ballast hummel --config FILE` and `crush-test --config FILE` (docs/config.md): TOML checked against
// the schemas. The first byte picks the reader, so one corpus serves both.
#include "ballast/sim/scenarios/crush_test.h"
#include "ballast/sim/scenarios/hummel.h"
#include "fuzz_sim_support.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size == 0) return 0;
  const bool crush = data[0] & 1;
  const std::string path = ballast::fuzz::as_file(data + 1, size - 1, "toml");
  ballast::fuzz::only_input_errors([&] {
    if (crush) {
      ballast::sim::CrushTestSettings s;
      ballast::sim::read_crush_test_config(path, s);
    } else {
      ballast::sim::HummelSettings s;
      ballast::sim::read_hummel_config(path, s);
    }
  });
  return 0;
}
