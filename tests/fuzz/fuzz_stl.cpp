// STL, ascii and binary: the shape reader (io::read_stl: weld, hull) and the scan reader
// (scan::read_scan_file: binary STL parsed directly, ascii through assimp).
#include "ballast/shape/io/stl.h"
#include "ballast/shape/scan/read_mesh.h"
#include "fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string path = ballast::fuzz::as_file(data, size, "stl");
  ballast::fuzz::only_io_errors([&] { ballast::io::read_stl(path); });
  ballast::fuzz::only_io_errors([&] { ballast::scan::read_scan_file(path); });
  return 0;
}
