// OFF: the shape reader (io::read_off, validated by the kernel) and the scan reader (io::read_off_mesh,
// fan-triangulated).
#include "ballast/shape/io/off.h"
#include "ballast/shape/scan/read_mesh.h"
#include "fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string path = ballast::fuzz::as_file(data, size, "off");
  ballast::fuzz::only_io_errors([&] { ballast::io::read_off(path); });
  ballast::fuzz::only_io_errors([&] { ballast::scan::read_scan_file(path); });
  return 0;
}
