// PCD point clouds: our own reader (scan/read_pcd.h: the header and data check, then the decoding), through the scan reader.
#include "ballast/shape/scan/read_mesh.h"
#include "fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string path = ballast::fuzz::as_file(data, size, "pcd");
  ballast::fuzz::only_io_errors([&] { ballast::scan::read_scan_file(path); });
  return 0;
}
