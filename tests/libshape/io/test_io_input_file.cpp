// Opening inputs: only regular files, within the size limit, and header counts that the bytes confirm.
#include <sys/stat.h>

#include <catch2/catch.hpp>
#include <cstdlib>
#include <filesystem>

#include "ballast/shape/io/atomic_file.h"
#include "ballast/shape/io/input_file.h"
#include "ballast/shape/io/json_file.h"
#include "ballast/shape/io/obj.h"
#include "ballast/shape/io/off.h"
#include "ballast/shape/io/shape_set.h"
#include "ballast/shape/io/stl.h"
#include "ballast/shape/io/yade_text.h"
#include "test_io_support.h"

using namespace ballast;
using namespace ballast::test;
using Catch::Matchers::Contains;
using Catch::Matchers::EndsWith;
using Catch::Matchers::StartsWith;

namespace {

// Sets an environment variable for one scope.
class ScopedEnv {
 public:
  ScopedEnv(const char* name, const char* value) : name_(name) {
    if (const char* old = std::getenv(name)) old_ = old, had_ = true;
    ::setenv(name, value, 1);
  }
  ~ScopedEnv() {
    if (had_)
      ::setenv(name_, old_.c_str(), 1);
    else
      ::unsetenv(name_);
  }

 private:
  const char* name_;
  std::string old_;
  bool had_ = false;
};

}  // namespace

TEST_CASE("io: a FIFO, a device or a folder as input is refused without blocking or reading", "[io]") {
  TempDir dir;
  const std::string fifo = dir.file("pipe.off");
  REQUIRE(::mkfifo(fifo.c_str(), 0600) == 0);
  // Nobody writes to the FIFO: opening it for reading would block forever.
  CHECK_THAT(io_error_of([&] { io::read_off(fifo); }), Contains("pipe.off") && Contains("FIFO"));
  CHECK_THAT(io_error_of([&] { io::read_shapes_any(fifo); }), Contains("pipe.off") && Contains("regular file"));
  // Symbolic links are followed: a link to /dev/zero is a device, not an endless file.
  for (const char* ext : {"stl", "off", "obj", "shapes.json", "txt"}) {
    const std::string link = dir.file(std::string("zero.") + ext);
    std::filesystem::create_symlink("/dev/zero", link);
    CHECK_THAT(io_error_of([&] { io::read_shapes_any(link); }), Contains(link) && Contains("character device"));
  }
  std::filesystem::create_directory(dir.file("folder.stl"));
  CHECK_THAT(io_error_of([&] { io::read_stl(dir.file("folder.stl")); }),
             Contains("folder.stl") && Contains("a folder"));
  CHECK_THAT(io_error_of([&] { io::read_file(dir.file("absent.obj")); }),
             Contains("cannot open") && Contains("absent.obj"));
}

TEST_CASE("io: inputs larger than BALLAST_MAX_INPUT_BYTES are refused, naming the limit and the variable", "[io]") {
  TempDir dir;
  const std::string path = dir.write("two_hundred.off", std::string(200, '#'));
  CHECK(io::max_input_bytes() == io::kDefaultMaxInputBytes);
  CHECK(io::read_input_file(path).size() == 200);
  {
    ScopedEnv limit(io::kMaxInputBytesVariable, "100");
    CHECK(io::max_input_bytes() == 100);
    CHECK_THAT(io_error_of([&] { io::read_off(path); }),
               Contains("two_hundred.off") && Contains("200 bytes") && Contains("BALLAST_MAX_INPUT_BYTES"));
  }
  {
    ScopedEnv limit(io::kMaxInputBytesVariable, "1K");
    CHECK(io::max_input_bytes() == 1024);
    CHECK(io::check_input_file(path) == 200);
  }
  for (const char* bad : {"lots", "-5", "0", "12X", "99999999999999999999"}) {
    ScopedEnv limit(io::kMaxInputBytesVariable, bad);
    CHECK_THAT(io_error_of([&] { io::max_input_bytes(); }), Contains("BALLAST_MAX_INPUT_BYTES") && Contains(bad));
  }
  ScopedEnv limit(io::kMaxInputBytesVariable, "8G");
  CHECK(io::max_input_bytes() == std::uint64_t{8} << 30);
}

TEST_CASE("io: a header count that the bytes cannot hold is refused before anything is allocated", "[io]") {
  CHECK_NOTHROW(io::check_claimed_count("f", 10, "points", 12, 120));
  CHECK_THAT(io_error_of([] { io::check_claimed_count("f.pcd:9", 1'000'000'000, "points", 12, 200); }),
             Contains("f.pcd:9") && Contains("1000000000 points") && Contains("more than"));
  CHECK_THAT(io_error_of([] { io::check_claimed_count("f", 11, "points", 12, 120); }),
             Contains("132 bytes") && Contains("only 120"));
  TempDir dir;
  // Counts above the cap are refused at the header line; below it, the text readers reserve only what
  // the bytes can hold and report the truncation where the lines run out.
  CHECK_THAT(io_error_of([&] { io::read_off(dir.write("cap.off", "OFF\n100000001 4 0\n0 0 0\n")); }),
             Contains("cap.off:2") && Contains("100000001 vertices") && Contains("more than the 100000000"));
  CHECK_THAT(io_error_of([&] { io::read_off(dir.write("cap_faces.off", "OFF\n4 999999999 0\n0 0 0\n")); }),
             Contains("cap_faces.off:2") && Contains("999999999 faces"));
  CHECK_THAT(io_error_of([&] { io::read_off(dir.write("lie.off", "OFF\n100000000 4 0\n0 0 0\n")); }),
             Contains("lie.off:3") && Contains("unexpected end of file") && Contains("vertex 1 of 100000000"));
  CHECK_THAT(io_error_of([&] { io::read_yade_text(dir.write("lie.txt", "1 500000000 4\n0 0 0\n")); }),
             Contains("lie.txt:1") && Contains("500000000 vertices"));
  CHECK(io::reserve_for(100'000'000, 6, 12) == 2);
  CHECK(io::reserve_for(3, 6, 1200) == 3);
}

TEST_CASE("io: coordinates beyond +-1e9 are refused with the file, the line and the triangle", "[io]") {
  TempDir dir;
  const std::string stl = dir.write("huge.stl",
                                    "solid a\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1e308 0 0\n"
                                    "vertex 0 1 0\nendloop\nendfacet\nendsolid\n");
  const std::string message = io_error_of([&] { io::read_stl(stl); });
  CHECK_THAT(message, Contains("huge.stl:5") && Contains("triangle 0") && Contains("out of range"));
  CHECK_THAT(message, !Contains("nan") && !Contains("collinear"));
  CHECK_THAT(io_error_of([&] {
               io::read_off(dir.write("far.off",
                                      "OFF\n4 4 0\n0 0 0\n1 0 0\n0 -2e9 0\n0 0 1\n"
                                      "3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 3\n"));
             }),
             Contains("far.off:5") && Contains("y coordinate"));
  CHECK_THAT(io_error_of([&] {
               io::read_shape_set(dir.write("far.shapes.json",
                                            R"({"format": "ballast-shapes", "version": 1, "units": "mm", "shapes": [
                 {"name": "a", "vertices": [[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 5e9]], "faces": []}]})"));
             }),
             Contains("far.shapes.json") && Contains("vertex 3") && Contains("z coordinate"));
  CHECK(io::coordinate_problem(1, -1e9, 1e9).empty());
}

TEST_CASE("io: 1e400 in a shape set names the file, the line, the column and the member", "[io]") {
  TempDir dir;
  const std::string path = dir.write("overflow.shapes.json",
                                     "{\"format\": \"ballast-shapes\", \"version\": 1, \"units\": \"m\",\n"
                                     " \"shapes\": [{\"name\": \"a\",\n"
                                     "   \"vertices\": [[0, 0, 0], [1, 1e400, 0]]}]}\n");
  CHECK(
      io_error_of([&] { io::read_shape_set(path); }) ==
      path +
          ":3:32: the number 1e400 at shapes[0].vertices[1][1] is out of range of a double, expected a finite number");
  const std::string syntax = dir.write("syntax.json", "{\"a\": [1, 2,]}");
  CHECK_THAT(io_error_of([&] { io::read_json_file(syntax); }),
             Contains("syntax.json: not valid JSON: parse error at line 1, column 13") && Contains("(at a[2])"));
  CHECK(io::parse_json_text("t", "{\"a\": [1, {\"b\": null}]}")["a"][1].contains("b"));
}

TEST_CASE("io: messages quoting a binary file's bytes stay one short printable line of valid UTF-8", "[io]") {
  CHECK(io::printable("plain text, k\xc3\xa1men") == "plain text, k\xc3\xa1men");
  CHECK(io::printable(std::string("a\nb\0c\x88\xff", 7)) == "a\\x0ab\\x00c\\x88\\xff");
  CHECK(io::printable("\xed\xa0\x80") == "\\xed\\xa0\\x80");  // a UTF-16 surrogate is not UTF-8
  TempDir dir;
  const std::string message = io_error_of([&] { io::read_off(dir.write("binary.off", "OFF\n\x01\x88 2\n")); });
  CHECK_THAT(message, Contains("binary.off:2") && Contains("\\x01\\x88"));
  CHECK(message.find('\n') == std::string::npos);
  // A 20 MB token (a damaged file's line of digits) is quoted by its ends, not whole.
  const std::string lines = "OFF\n8 6 0\n" + std::string(20'000'000, '7') + " 0 0\n";
  const std::string long_token = io_error_of([&] { io::read_off(dir.write("long.off", lines)); });
  CHECK(long_token.size() < 1000);
  CHECK_THAT(long_token, StartsWith(dir.file("long.off") + ":3") && Contains("bytes left out ...] 7777") && EndsWith("'"));
  CHECK(io::printable(std::string(900, 'a')) == std::string(900, 'a'));
}
