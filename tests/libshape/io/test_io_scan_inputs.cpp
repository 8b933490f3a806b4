// Hostile scan files (issue 17): every one is refused with one line naming it, before any allocation
// that the file's bytes do not confirm; none crashes, blocks or reads without limit.
#include <sys/stat.h>

#include <catch2/catch.hpp>
#include <cstring>
#include <filesystem>
#include <random>

#include "ballast/shape/scan/read_pcd.h"
#include "ballast/shape/scan/read_mesh.h"
#include "test_io_support.h"

using namespace ballast;
using namespace ballast::test;
using Catch::Matchers::Contains;

namespace {

const std::string kPcdHead = "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\n";

std::string read_error(const std::string& path) {
  return io_error_of([&] { scan::read_scan_file(path); });
}

std::string binary_points(const std::vector<float>& xyz) {
  std::string bytes(xyz.size() * 4, '\0');
  std::memcpy(bytes.data(), xyz.data(), bytes.size());
  return bytes;
}

std::string le32(uint32_t x) {
  std::string b(4, '\0');
  for (int i = 0; i < 4; ++i) b[i] = static_cast<char>((x >> (8 * i)) & 0xff);
  return b;
}

}  // namespace

TEST_CASE("scan io: a PCD that is not one is refused by our header check", "[io][scan]") {
  TempDir dir;
  CHECK_THAT(read_error(dir.write("hello.pcd", "hello\n")), Contains("hello.pcd:1") && Contains("not a PCD file"));
  std::mt19937 rng(17);
  std::string noise(4096, '\0');
  for (char& c : noise) c = static_cast<char>(rng());
  const std::string message = read_error(dir.write("random.pcd", noise));
  CHECK_THAT(message, Contains("random.pcd"));
  CHECK(message.find('\n') == std::string::npos);
  CHECK_THAT(read_error(dir.write("empty.pcd", "")), Contains("empty.pcd") && Contains("empty file"));
  CHECK_THAT(read_error(dir.write("nofields.pcd", "VERSION 0.7\nWIDTH 3\nPOINTS 3\nDATA ascii\n")),
             Contains("nofields.pcd:2") && Contains("before FIELDS"));
  CHECK_THAT(read_error(dir.write("noxyz.pcd",
                                  "FIELDS a b c\nSIZE 4 4 4\nTYPE F F F\nWIDTH 1\nPOINTS 1\nDATA ascii\n1 2 3\n")),
             Contains("noxyz.pcd") && Contains("'x' is missing"));
  CHECK_THAT(read_error(dir.write("double.pcd",
                                  "FIELDS x y z\nSIZE 8 4 4\nTYPE F F F\nWIDTH 1\nPOINTS 1\nDATA ascii\n1 2 3\n")),
             Contains("'x' is not one float32"));
  CHECK_THAT(read_error(dir.write("size.pcd", "FIELDS x y z\nSIZE 4 4 3\nTYPE F F F\nWIDTH 1\nDATA ascii\n1 2 3\n")),
             Contains("size.pcd:2") && Contains("SIZE of field 'z' is 3"));
  CHECK_THAT(read_error(dir.write("order.pcd", "FIELDS x y z\nTYPE F F F\nSIZE 4 4 4\nWIDTH 1\nDATA ascii\n1 2 3\n")),
             Contains("order.pcd:2") && Contains("before SIZE"));
  CHECK_THAT(read_error(dir.write("grid.pcd", kPcdHead + "WIDTH 2\nHEIGHT 2\nPOINTS 3\nDATA ascii\n1 2 3\n")),
             Contains("WIDTH x HEIGHT = 2 x 2 is not POINTS 3"));
}

TEST_CASE("scan io: a PCD header claiming 10^9 points is refused without allocating for them", "[io][scan]") {
  TempDir dir;
  // The 200-byte file of issue 17 that took 11.7 GB.
  CHECK_THAT(
      read_error(dir.write("billion.pcd", kPcdHead + "WIDTH 1000000000\nHEIGHT 1\nPOINTS 1000000000\nDATA binary\n")),
      Contains("billion.pcd:6") && Contains("WIDTH"));
  CHECK_THAT(read_error(dir.write("lying.pcd", kPcdHead + "WIDTH 10000000\nHEIGHT 1\nPOINTS 10000000\nDATA binary\n" +
                                                   binary_points({0, 0, 0}))),
             Contains("lying.pcd:9") && Contains("10000000 points") && Contains("only 12 follow"));
  CHECK_THAT(read_error(dir.write("lying_ascii.pcd", kPcdHead + "WIDTH 5\nPOINTS 5\nDATA ascii\n0 0 0\n1 0 0\n")),
             Contains("lying_ascii.pcd") && Contains("5 points"));
  CHECK_THAT(read_error(dir.write("short_line.pcd", kPcdHead + "WIDTH 2\nPOINTS 2\nDATA ascii\n0 0 0\n1 0\n")),
             Contains("short_line.pcd:10") && Contains("point 1 has 2 values, expected 3"));
  CHECK_THAT(read_error(dir.write("packed.pcd", kPcdHead + "WIDTH 4\nPOINTS 4\nDATA binary_compressed\n" + le32(10) +
                                                    le32(4000000) + std::string(10, 'a'))),
             Contains("packed.pcd:8") && Contains("unpacks to 4000000 bytes"));
  CHECK_THAT(read_error(dir.write("cut_packed.pcd", kPcdHead + "WIDTH 1\nPOINTS 1\nDATA binary_compressed\n" +
                                                        le32(1000) + le32(12) + "abc")),
             Contains("cut_packed.pcd:8") && Contains("truncated"));
}

TEST_CASE("scan io: valid PCD files (ascii, binary, organised) still read", "[io][scan]") {
  TempDir dir;
  const auto ascii =
      scan::read_scan_file(dir.write("ok.pcd", "# .PCD v0.7\n" + kPcdHead +
                                                   "WIDTH 4\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 4\nDATA ascii\n"
                                                   "0 0 0\n1 0 0\n0 1 0\nnan nan nan\n"));
  CHECK(ascii.mesh.vertices.size() == 3);  // the NaN point is skipped with a warning
  CHECK(ascii.warnings.size() == 1);
  const auto binary = scan::read_scan_file(dir.write(
      "ok_binary.pcd", "FIELDS x y z rgb\nSIZE 4 4 4 4\nTYPE F F F U\nWIDTH 2\nHEIGHT 2\nPOINTS 4\nDATA binary\n" +
                           binary_points({0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0})));
  REQUIRE(binary.mesh.vertices.size() == 4);
  CHECK(binary.mesh.vertices[3] == Vec3(0, 0, 1));
  const scan::PcdHeader h = scan::check_pcd("t.pcd",
                                            "FIELDS x y z normal\nSIZE 4 4 4 4\nTYPE F F F F\nCOUNT 1 1 1 3\n"
                                            "WIDTH 1\nPOINTS 1\nDATA binary\n" +
                                                std::string(24, '\0'));
  CHECK(h.point_bytes == 24);
  CHECK(h.values_per_point == 6);
  CHECK(h.points == 1);
}

TEST_CASE("scan io: an OFF scan with a face index out of range is refused as info refuses it", "[io][scan]") {
  TempDir dir;
  const std::string head = "OFF\n4 4 6\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n3 0 2 1\n3 0 1 3\n3 0 3 2\n";
  CHECK_THAT(read_error(dir.write("index.off", head + "3 1 2 9\n")),
             Contains("index.off:10") && Contains("out of range"));
  CHECK_THAT(read_error(dir.write("lie.off", "OFF\n50000000 1 0\n0 0 0\n")),
             Contains("lie.off:3") && Contains("vertex 1 of 50000000"));
  const auto ok = scan::read_scan_file(dir.write("ok.off", head + "3 1 2 3\n"));
  CHECK(ok.mesh.triangles.size() == 4);
  // COFF: colours after the coordinates.
  const auto coloured = scan::read_scan_file(dir.write("c.off",
                                                       "COFF\n4 4 6\n0 0 0 9 9 9 1\n1 0 0 9 9 9 1\n0 1 0 9 9 9 1\n"
                                                       "0 0 1 9 9 9 1\n3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 3\n"));
  CHECK(coloured.mesh.vertices[1] == Vec3(1, 0, 0));
}

TEST_CASE("scan io: a PLY whose element count overflows the size check is refused", "[io][scan]") {
  TempDir dir;
  // 2^62 records of 4 bytes: the product wraps to 0 in 64 bits, which passed the old check.
  CHECK_THAT(read_error(dir.write("wrap.ply",
                                  "ply\nformat binary_little_endian 1.0\nelement vertex 4611686018427387904\n"
                                  "property float x\nend_header\n")),
             Contains("wrap.ply") && Contains("4611686018427387904"));
  CHECK_THAT(read_error(dir.write("float_count.ply",
                                  "ply\nformat binary_little_endian 1.0\nelement face 1\n"
                                  "property list double int vertex_indices\nend_header\n" +
                                      std::string(8, '\x7f'))),
             Contains("float_count.ply") && Contains("count type"));
}

TEST_CASE("scan io: scan coordinates beyond +-1e9 name the file and the triangle or point", "[io][scan]") {
  TempDir dir;
  CHECK_THAT(read_error(dir.write("far.xyz", "0 0 0\n1 0 0\n0 1e300 0\n")), Contains("far.xyz") && Contains("point 2"));
  std::string stl(84, '\0');
  stl[80] = 1;
  std::string triangle(50, '\0');
  const float big = 3e38f;
  std::memcpy(triangle.data() + 12 + 12, &big, 4);  // the second vertex's x
  CHECK_THAT(read_error(dir.write("far.stl", stl + triangle)),
             Contains("far.stl") && Contains("triangle 0") && Contains("out of range"));
}

TEST_CASE("scan io: a FIFO or a device given as a scan is refused without blocking", "[io][scan]") {
  TempDir dir;
  const std::string fifo = dir.file("pipe.pcd");
  REQUIRE(::mkfifo(fifo.c_str(), 0600) == 0);
  CHECK_THAT(read_error(fifo), Contains("pipe.pcd") && Contains("FIFO"));
  for (const char* name : {"zero.stl", "zero.obj", "zero.ply", "zero.off", "zero.xyz", "zero.pcd"}) {
    std::filesystem::create_symlink("/dev/zero", dir.file(name));
    CHECK_THAT(read_error(dir.file(name)), Contains(name) && Contains("character device"));
  }
}

TEST_CASE("scan io: a binary PLY with a face index out of range is refused (assimp aborted on it)", "[io][scan]") {
  // Found by fuzz_ply: assimp's triangulation hit ai_assert and aborted the process.
  TempDir dir;
  std::string ply = "ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
                    "property float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n";
  ply += binary_points({0, 0, 0, 1, 0, 0, 0, 1, 0});
  ply += std::string(1, '\3') + le32(0) + le32(1) + le32(1803);
  CHECK_THAT(read_error(dir.write("index.ply", ply)),
             Contains("index.ply") && Contains("face 0 has vertex index 1803, expected 0 to 2"));
  // A list count of 255 items where 12 bytes remain: a truncation, not a read past the end.
  std::string cut = ply.substr(0, ply.size() - 13) + std::string(1, '\xff') + le32(0) + le32(1) + le32(2);
  CHECK_THAT(read_error(dir.write("cut.ply", cut)), Contains("cut.ply") && Contains("truncated binary PLY"));
}

TEST_CASE("scan io: a malformed ascii STL scan is one error, not an assimp leak", "[io][scan]") {
  // Found by fuzz_stl: assimp's ascii STL reader leaked on this line (LeakSanitizer).
  TempDir dir;
  const std::string stl = "solid t\n facet normal 0 0 -1\n  outer loop\n   vertex 0 0 0\n   vertex 0  normal 0 -1 0\n"
                          "   vertex 0 1 0\n  endloop\n endfacet\nendsolid t\n";
  CHECK_THAT(read_error(dir.write("leak.stl", stl)), Contains("leak.stl:5") && Contains("expected 3 coordinates, got 5"));
}
