// OBJ: lossless round trips, the reference forms of faces, ignored statements, errors.
#include <catch2/catch.hpp>

#include "ballast/shape/io/obj.h"
#include "test_io_support.h"

using namespace ballast;
using namespace ballast::test;
using Catch::Matchers::Contains;

TEST_CASE("io: OBJ round trip is bit-exact", "[io]") {
  TempDir dir;
  for (const ConvexPolyhedron& shape : sample_shapes()) {
    const std::string path = dir.file("shape.obj");
    io::write_obj(shape, path);
    const ConvexPolyhedron back = io::read_obj(path);
    CHECK(back.vertices() == shape.vertices());
    CHECK(back.faces() == shape.faces());
  }
}

TEST_CASE("io: OBJ reader takes every face reference form and skips decoration", "[io]") {
  TempDir dir;
  const std::string path = dir.write("tetra.obj",
                                     "# exported by some tool\n"
                                     "mtllib rock.mtl\n"
                                     "o rock\n"
                                     "v 0 0 0\nv 1 0 0 1.0\nv 0 1 0 0.5 0.5 0.5\nv 0 0 1\n"
                                     "vt 0 0\nvt 1 0\nvt 0 1\n"
                                     "vn 0 0 -1\n"
                                     "g faces\nusemtl stone\ns off\n"
                                     "f 1 3 2\n"
                                     "f 1/1 2/2 4/3\n"
                                     "f 1/1/1 4/2/1 3/3/1\n"
                                     "f -3//1 -2//1 -1//1\n"
                                     "l 1 2\n");
  const ConvexPolyhedron p = io::read_obj(path);
  CHECK(p.num_vertices() == 4);
  CHECK(p.num_faces() == 4);
  CHECK(p.volume() == Approx(1.0 / 6));
}

TEST_CASE("io: malformed OBJ files give path:line and what was expected", "[io]") {
  TempDir dir;
  const std::string verts = "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\n";
  auto error_for = [&](const std::string& name, const std::string& text) {
    const std::string path = dir.write(name, text);
    return io_error_of([&] { io::read_obj(path); });
  };
  CHECK_THAT(error_for("empty.obj", ""), Contains("empty.obj") && Contains("no vertices"));
  CHECK_THAT(error_for("coords.obj", "v 0 0\n"), Contains("coords.obj:1") && Contains("expected 3 coordinates"));
  CHECK_THAT(error_for("nan.obj", "v 0 0 NaN\n"), Contains("nan.obj:1") && Contains("finite"));
  CHECK_THAT(error_for("token.obj", verts + "f 1 2 three\n"), Contains("token.obj:5") && Contains("'three'"));
  CHECK_THAT(error_for("zero.obj", verts + "f 0 1 2\n"), Contains("zero.obj:5") && Contains("1-based"));
  CHECK_THAT(error_for("range.obj", verts + "f 1 3 2\nf 1 2 9\n"), Contains("range.obj:6") && Contains("out of range"));
  CHECK_THAT(error_for("negative.obj", verts + "f -5 -1 -2\n"), Contains("negative.obj:5") && Contains("before the first vertex"));
  CHECK_THAT(error_for("keyword.obj", verts + "curv 0 1 1 2\n"), Contains("keyword.obj:5") && Contains("unsupported statement 'curv'"));
  CHECK_THAT(error_for("open.obj", verts + "f 1 3 2\nf 1 2 4\n"), Contains("open.obj: "));
}
