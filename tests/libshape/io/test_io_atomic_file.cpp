// All-or-nothing writes and whole-file reads.
#include <catch2/catch.hpp>

#include "ballast/shape/io/atomic_file.h"
#include "test_io_support.h"

using namespace ballast;
using namespace ballast::test;
using Catch::Matchers::Contains;

TEST_CASE("io: write_file_atomically writes the file and leaves no temporary", "[io]") {
  TempDir dir;
  const std::string path = dir.file("out.txt");
  io::write_file_atomically(path, [](std::ostream& out) { out << "hello\n"; });
  CHECK(io::read_file(path) == "hello\n");
  io::write_file_atomically(path, [](std::ostream& out) { out << "replaced"; });
  CHECK(io::read_file(path) == "replaced");
  CHECK(dir.listing() == std::vector<std::string>{"out.txt"});
}

TEST_CASE("io: a writer that throws leaves the previous file intact and no temporary", "[io]") {
  TempDir dir;
  const std::string path = dir.write("keep.txt", "previous contents");
  const std::string message = io_error_of([&] {
    io::write_file_atomically(path, [](std::ostream& out) {
      out << "half of the new contents";
      throw std::runtime_error("generator failed");
    });
  });
  CHECK_THAT(message, Contains("keep.txt") && Contains("generator failed"));
  CHECK(slurp(path) == "previous contents");
  CHECK(dir.listing() == std::vector<std::string>{"keep.txt"});
}

TEST_CASE("io: a stream failure inside the writer is an error", "[io]") {
  TempDir dir;
  const std::string path = dir.write("keep.txt", "previous contents");
  const std::string message =
      io_error_of([&] { io::write_file_atomically(path, [](std::ostream& out) { out.setstate(std::ios::badbit); }); });
  CHECK_THAT(message, Contains("keep.txt"));
  CHECK(slurp(path) == "previous contents");
  CHECK(dir.listing() == std::vector<std::string>{"keep.txt"});
}

TEST_CASE("io: writing into a missing directory throws and creates nothing", "[io]") {
  TempDir dir;
  const std::string path = dir.file("no/such/dir/out.txt");
  CHECK_THAT(io_error_of([&] { io::write_file_atomically(path, [](std::ostream& out) { out << "x"; }); }),
             Contains("no/such/dir/out.txt"));
  CHECK(dir.listing().empty());
}

TEST_CASE("io: read_file names the file and the reason", "[io]") {
  TempDir dir;
  CHECK_THAT(io_error_of([&] { io::read_file(dir.file("missing.off")); }),
             Contains("cannot open") && Contains("missing.off") && Contains("No such file"));
  CHECK(io::read_file(dir.write("empty", "")).empty());
  const std::string binary("a\0b\r\n", 5);
  CHECK(io::read_file(dir.write("binary", binary)) == binary);
}
