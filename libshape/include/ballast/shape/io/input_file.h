// Opening the files that readers read, and the limits on what a file may claim. Every reader of the
// library (shape formats, scans, point clouds; the DEM's scene and checkpoint readers through
// read_file) opens its input here, so that a FIFO, a device, a folder or an oversized file is refused
// with one line naming it before anything is read, and a header's element count is checked against
// the bytes present before anything is allocated for it. The limits are documented in docs/formats.md.
#pragma once
#include <cstdint>
#include <string>
#include <string_view>

#include "ballast/shape/io/io_error.h"

namespace ballast::io {

// The largest input file read, unless the environment variable BALLAST_MAX_INPUT_BYTES says otherwise
// (a byte count, optionally with a suffix K, M or G for KiB, MiB, GiB: "512M", "8G").
inline constexpr std::uint64_t kDefaultMaxInputBytes = std::uint64_t{2} << 30;  // 2 GiB
inline constexpr const char* kMaxInputBytesVariable = "BALLAST_MAX_INPUT_BYTES";
// The most elements (vertices, faces, triangles, points) a header may announce, whatever the file size:
// a reader holds several tens of bytes per element, so this keeps one file within a few GB of memory.
inline constexpr std::uint64_t kMaxElements = 100'000'000;

// The limit in force; IoError naming the variable when its value is not a size.
std::uint64_t max_input_bytes();

// Checks that `path` names a regular file (symbolic links are followed) no larger than
// max_input_bytes(), and returns its size. Never opens it, so a FIFO cannot block and a device is not
// touched. IoError: "cannot open <path>: <strerror>", "<path>: not a regular file (a FIFO) ...",
// "<path>: 3 GiB (...) is more than the limit on inputs ...".
std::uint64_t check_input_file(const std::string& path);

// The whole file, after check_input_file; the read stops with an IoError if the file grows past the
// limit meanwhile. IoError "cannot read <path>: <strerror>" when reading fails.
std::string read_input_file(const std::string& path);

// For a header that announces `count` elements of at least `min_bytes_each` bytes each when
// `bytes_available` bytes follow it: IoError "<where>: the header announces <count> <what>, ..." when
// the count exceeds kMaxElements or cannot fit in the bytes present (a truncated file or a corrupt
// count). Call it before reserving or resizing anything by `count`. Text readers that read element by
// element until the end of the file pass min_bytes_each = 0 (the cap only) and reserve at most what
// the bytes can hold (reserve_for), so that a short file keeps its precise "unexpected end of file,
// expected vertex 3 of 4".
void check_claimed_count(std::string_view where, std::uint64_t count, std::string_view what,
                         std::uint64_t min_bytes_each, std::uint64_t bytes_available);

// How many elements to reserve for a claimed count: no more than `bytes_available` / `min_bytes_each`.
inline std::size_t reserve_for(std::uint64_t count, std::uint64_t min_bytes_each, std::uint64_t bytes_available) {
  const std::uint64_t fit = bytes_available / (min_bytes_each ? min_bytes_each : 1);
  return static_cast<std::size_t>(count < fit ? count : fit);
}

// Coordinates read from files must lie within +-kMaxCoordinate (in the file's units): beyond that,
// volumes and moments (fifth powers of lengths) overflow or lose all precision. Rocks are metres or
// millimetres across, so this refuses only corrupt or mis-scaled files.
inline constexpr double kMaxCoordinate = 1e9;
// "" if every component is finite and within the bound; else what is wrong with it, for a message
// ("the x coordinate 1e+308 is beyond +-1e9 ...", "the y coordinate is nan, expected a finite number").
std::string coordinate_problem(double x, double y, double z);

}  // namespace ballast::io
