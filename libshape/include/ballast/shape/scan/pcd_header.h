// Our own check of a PCD file (Point Cloud Library's format, v0.6/v0.7), run before PCL sees it: PCL's
// reader trusts its header (it allocates POINTS x point size before reading, and crashes on a header
// without fields), so every file is checked here first, and only a file that passes goes to PCL.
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

}  // namespace ballast::scan
