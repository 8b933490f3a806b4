// Checkpoints (`simulate --restart`): the input is a checkpoint without its trailing FNV-1a checksum,
// which is appended here, so that the fuzzer explores the sections behind the check rather than the
// check (a damaged checksum is one comparison, tested in tests/sim/io). Seeds are real checkpoints
// with their checksum cut off (seeds.sh).
#include <cstring>
#include <string>

#include "ballast/sim/checkpoint.h"
#include "ballast/sim/fnv1a.h"
#include "fuzz_sim_support.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  std::string bytes(reinterpret_cast<const char*>(data), size);
  const std::uint64_t sum = ballast::sim::fnv1a(std::string_view(reinterpret_cast<const char*>(data), size));
  bytes.append(reinterpret_cast<const char*>(&sum), sizeof sum);
  const std::string path = ballast::fuzz::as_file(reinterpret_cast<const uint8_t*>(bytes.data()), bytes.size(), "bin");
  ballast::fuzz::only_input_errors([&] { ballast::sim::read_checkpoint(path); });
  return 0;
}
