// Yade's textPolyhedra packs (.txt): counts, vertices and face indices per body, each body a hull.
#include "ballast/shape/io/yade_text.h"
#include "fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string path = ballast::fuzz::as_file(data, size, "txt");
  ballast::fuzz::only_io_errors([&] { ballast::io::read_yade_text(path); });
  return 0;
}
