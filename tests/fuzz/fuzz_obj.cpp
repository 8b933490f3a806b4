// Wavefront OBJ: the shape reader (io::read_obj) and the scan reader (through assimp).
#include "ballast/shape/io/obj.h"
#include "ballast/shape/scan/read_mesh.h"
#include "fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string path = ballast::fuzz::as_file(data, size, "obj");
  ballast::fuzz::only_io_errors([&] { ballast::io::read_obj(path); });
  ballast::fuzz::only_io_errors([&] { ballast::scan::read_scan_file(path); });
  return 0;
}
