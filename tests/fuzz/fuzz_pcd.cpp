// PCD point clouds: our header and data check (scan::check_pcd), then PCL, through the scan reader.
#include "ballast/shape/scan/read_mesh.h"
#include "fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string path = ballast::fuzz::as_file(data, size, "pcd");
  ballast::fuzz::only_io_errors([&] { ballast::scan::read_scan_file(path); });
  return 0;
}
