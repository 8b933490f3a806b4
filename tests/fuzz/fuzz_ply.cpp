// PLY meshes and faceless clouds, ascii and binary: the scan reader (our header and body check, then
// assimp).
#include "ballast/shape/scan/read_mesh.h"
#include "fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string path = ballast::fuzz::as_file(data, size, "ply");
  ballast::fuzz::only_io_errors([&] { ballast::scan::read_scan_file(path); });
  return 0;
}
