// STL: ascii is lossless, binary is float32; detection of the two and of lying headers.
#include <catch2/catch.hpp>

#include <cstring>

#include "ballast/shape/io/stl.h"
#include "test_io_support.h"

using namespace ballast;
using namespace ballast::test;
using Catch::Matchers::Contains;

TEST_CASE("io: ascii STL round trip is bit-exact", "[io]") {
  TempDir dir;
  for (const ConvexPolyhedron& shape : sample_shapes()) {
    const std::string path = dir.file("shape.stl");
    io::write_stl(shape, path, io::StlFormat::Ascii);
    CHECK(slurp(path).rfind("solid", 0) == 0);
    const ConvexPolyhedron back = io::read_stl(path);
    CHECK(identical_geometry(back, shape));  // the hull merged the fan triangles back into the faces
  }
}

TEST_CASE("io: binary STL round trip is within float32 precision", "[io]") {
  TempDir dir;
  for (const ConvexPolyhedron& shape : sample_shapes()) {
    const std::string path = dir.file("shape.stl");
    io::write_stl(shape, path);  // binary is the default
    int triangles = 0;
    for (int f = 0; f < shape.num_faces(); ++f) triangles += static_cast<int>(shape.face(f).size()) - 2;
    CHECK(slurp(path).size() == 84 + 50 * static_cast<size_t>(triangles));
    const ConvexPolyhedron back = io::read_stl(path);
    REQUIRE(back.num_vertices() == shape.num_vertices());
    CHECK(back.num_faces() == shape.num_faces());
    const auto a = sorted_vertices(shape), b = sorted_vertices(back);
    for (size_t i = 0; i < a.size(); ++i) CHECK((a[i] - b[i]).norm() <= 1e-6 * a[i].norm());
    CHECK(back.volume() == Approx(shape.volume()).epsilon(1e-6));
  }
}

TEST_CASE("io: binary STL whose header starts with 'solid' is still read as binary", "[io]") {
  TempDir dir;
  const std::string path = dir.file("cube.stl");
  io::write_stl(sample_cube(), path, io::StlFormat::Binary);
  std::string bytes = slurp(path);
  std::memcpy(bytes.data(), "solid but binary, as some exporters write", 41);
  const ConvexPolyhedron back = io::read_stl(dir.write("solid_header.stl", bytes));
  CHECK(back.num_faces() == 6);
}

TEST_CASE("io: ascii STL with unusual layout but valid structure is read", "[io]") {
  TempDir dir;
  const std::string tri = "  facet normal 0 0 0\n    outer loop\n";
  auto facet = [&](const char* a, const char* b, const char* c) {
    return tri + "      vertex " + a + "\n      vertex " + b + "\n      vertex " + c + "\n    endloop\n  endfacet\n";
  };
  // Windows line ends, inward winding and two solids: winding and normals are ignored.
  const std::string text = "solid one\r\n" + facet("0 0 0", "1 0 0", "0 1 0") + facet("0 0 0", "0 0 1", "1 0 0") +
                           "endsolid one\nsolid two\n" + facet("0 0 0", "0 1 0", "0 0 1") +
                           facet("1 0 0", "0 0 1", "0 1 0") + "endsolid two\n";
  const ConvexPolyhedron p = io::read_stl(dir.write("tetra.stl", text));
  CHECK(p.num_vertices() == 4);
  CHECK(p.volume() == Approx(1.0 / 6));
}

TEST_CASE("io: malformed STL files are errors naming the file", "[io]") {
  TempDir dir;
  auto error_for = [&](const std::string& name, const std::string& bytes) {
    const std::string path = dir.write(name, bytes);
    return io_error_of([&] { io::read_stl(path); });
  };
  CHECK_THAT(error_for("empty.stl", ""), Contains("empty.stl") && Contains("empty file"));
  CHECK_THAT(error_for("tiny.stl", "hello"), Contains("tiny.stl") && Contains("too short"));

  io::write_stl(sample_cube(), dir.file("cube.stl"));
  const std::string good = slurp(dir.file("cube.stl"));
  CHECK_THAT(error_for("lying.stl", good.substr(0, good.size() - 50)),
             Contains("lying.stl") && Contains("header says 12 triangles") && Contains("684 bytes") && Contains("634"));
  std::string nan_binary = good;
  const float nan = std::numeric_limits<float>::quiet_NaN();
  std::memcpy(nan_binary.data() + 84 + 12, &nan, 4);
  CHECK_THAT(error_for("nan.stl", nan_binary), Contains("nan.stl") && Contains("triangle 0") && Contains("non-finite"));

  io::write_stl(sample_cube(), dir.file("cube_ascii.stl"), io::StlFormat::Ascii);
  const std::string ascii = slurp(dir.file("cube_ascii.stl"));
  CHECK_THAT(error_for("cut.stl", ascii.substr(0, ascii.find('\n', ascii.size() / 2) + 1)), Contains("cut.stl:") && Contains("unexpected end of file"));
  std::string bad = ascii;
  bad.replace(bad.find("vertex ") + 7, 1, "q");
  CHECK_THAT(error_for("token.stl", bad), Contains("token.stl:4") && Contains("expected a number"));
  CHECK_THAT(error_for("four.stl", "solid x\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 1 0\n"
                                   "vertex 1 1 0\nendloop\nendfacet\nendsolid x\n"),
             Contains("four.stl:7") && Contains("fourth vertex"));
  CHECK_THAT(error_for("flat.stl", "solid x\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 1 0\n"
                                   "endloop\nendfacet\nendsolid x\n"),
             Contains("flat.stl: "));
}
