// The native shape set (.shapes.json): JSON parsing with located errors, the format's checks, and
// every shape through the kernel.
#include "ballast/shape/io/shape_set.h"
#include "fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string path = ballast::fuzz::as_file(data, size, "shapes.json");
  ballast::fuzz::only_io_errors([&] { ballast::io::read_shape_set(path); });
  return 0;
}
