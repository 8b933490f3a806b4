// Lab recordings of a compression test (CSV: delimiters, units in the header, decimal commas, phases)
// and their sieve analyses (read_recording_psd); the first byte picks the reader.
#include "ballast/sim/calibrate/recording.h"
#include "fuzz_sim_support.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size == 0) return 0;
  const bool psd = data[0] & 1;
  const std::string path = ballast::fuzz::as_file(data + 1, size - 1, "csv");
  ballast::fuzz::only_input_errors([&] {
    if (psd)
      ballast::sim::read_recording_psd(path);
    else
      ballast::sim::read_recording(path);
  });
  return 0;
}
