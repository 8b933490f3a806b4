// Our own reader of PCD files (Point Cloud Library's format, v0.6/v0.7). PCL's reader is not used: it
// trusts its header (it allocates POINTS x point size before reading, crashes on a header without
// fields, and read past its buffer on files our checks passed, found by tests/fuzz/fuzz_pcd.cpp). The
// whole file is checked first (check_pcd), then x, y and z are decoded from the checked layout; the
// points agree bit for bit with PCL's on files PCL writes (tests/libshape/scan/test_read_pcd.cpp).
//
// Accepted: '#' comment lines and blank lines; then, in this order, VERSION (optional), FIELDS, SIZE,
// TYPE, COUNT (optional, default 1 each), WIDTH, HEIGHT (optional, default 1), VIEWPOINT (optional, 7
// numbers), POINTS and DATA ascii | binary | binary_compressed.
// SIZE is 1, 2, 4 or 8; TYPE I or U with sizes 1, 2, 4, F with 4 or 8; x, y and z are fields of one
// float32 each. WIDTH x HEIGHT = POINTS, at most io::kMaxElements, and the data must hold them: ascii,
// a line of exactly the header's number of values per point; binary, POINTS x point size bytes;
// binary_compressed, the two sizes (uncompressed = POINTS x point size) and the compressed bytes.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "ballast/shape/scan/scan_mesh.h"

namespace ballast::scan {

struct PcdField {
  std::string name;
  int size = 4;     // bytes per value
  char type = 'F';  // I, U or F
  int count = 1;    // values per point
};

struct PcdHeader {
  std::vector<PcdField> fields;
  std::uint64_t width = 0, height = 1, points = 0;
  std::string data;             // "ascii", "binary" or "binary_compressed"
  std::size_t data_offset = 0;  // the first byte after the DATA line
  std::size_t point_bytes = 0;  // sum of size x count over the fields
  std::size_t values_per_point = 0;
};

// The header of `bytes` (the whole file), checked against its data; io::IoError "path:line: what" else.
PcdHeader check_pcd(const std::string& path, const std::string& bytes);

// The points of the PCD file `path` (its bytes read through io::read_input_file, with its limits).
// Points with a NaN or infinite coordinate are skipped with one warning; none left is an io::IoError.
TriangleMesh read_pcd(const std::string& path, std::vector<std::string>& warnings);

// The same from the file's bytes (`path` only names it in messages).
TriangleMesh read_pcd_bytes(const std::string& path, const std::string& bytes, std::vector<std::string>& warnings);

}  // namespace ballast::scan
