// OFF: lossless round trips, the accepted dialect, and one precise error per kind of bad file.
#include <catch2/catch.hpp>

#include "ballast/shape/io/off.h"
#include "test_io_support.h"

using namespace ballast;
using namespace ballast::test;
using Catch::Matchers::Contains;

TEST_CASE("io: OFF round trip is bit-exact", "[io]") {
  TempDir dir;
  for (const ConvexPolyhedron& shape : sample_shapes()) {
    const std::string path = dir.file("shape.off");
    io::write_off(shape, path);
    const ConvexPolyhedron back = io::read_off(path);
    CHECK(back.vertices() == shape.vertices());  // from_mesh keeps the order: same vertices, same indices
    CHECK(back.faces() == shape.faces());
    CHECK(back.volume() == shape.volume());
  }
}

TEST_CASE("io: OFF reader accepts comments, blank lines, counts on the header line and polygons", "[io]") {
  TempDir dir;
  const std::string path = dir.write("tetra_box.off",
                                     "# a unit cube\n"
                                     "\n"
                                     "OFF 8 6 12   # counts on the header line\n"
                                     "0 0 0\n1 0 0\n0 1 0\n1 1 0\n"
                                     "\t0 0 1\r\n1 0 1\n0 1 1\n+1 1 1e0\n"
                                     "4 0 4 6 2\n4 1 3 7 5\n4 0 1 5 4\n4 2 6 7 3\n"
                                     "4 0 2 3 1 255 0 0   # a colour after the indices\n"
                                     "4 4 5 7 6\n");
  const ConvexPolyhedron p = io::read_off(path);
  CHECK(p.num_faces() == 6);
  CHECK(p.volume() == Approx(1.0));
  // Without the header word at all.
  const ConvexPolyhedron q = io::read_off(dir.write("bare.off", "4 4 6\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n"
                                                                "3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 3\n"));
  CHECK(q.volume() == Approx(1.0 / 6));
}

TEST_CASE("io: malformed OFF files give path:line and what was expected", "[io]") {
  TempDir dir;
  const std::string head = "OFF\n4 4 6\n";
  const std::string verts = "0 0 0\n1 0 0\n0 1 0\n0 0 1\n";
  const std::string faces = "3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 3\n";
  auto error_for = [&](const std::string& name, const std::string& text) {
    const std::string path = dir.write(name, text);
    return io_error_of([&] { io::read_off(path); });
  };
  CHECK_THAT(error_for("empty.off", ""), Contains("empty.off") && Contains("empty file"));
  CHECK_THAT(error_for("truncated.off", head + "0 0 0\n1 0 0\n"),
             Contains("truncated.off:4") && Contains("unexpected end of file") && Contains("vertex 2 of 4"));
  CHECK_THAT(error_for("no_faces.off", head + verts + "3 0 2 1\n"), Contains("no_faces.off:7") && Contains("face 1 of 4"));
  CHECK_THAT(error_for("two_coords.off", head + "0 0 0\n1 0\n0 1 0\n0 0 1\n" + faces),
             Contains("two_coords.off:4: expected 3 coordinates, got 2"));
  CHECK_THAT(error_for("bad_token.off", head + "0 0 0\n1 0 x1\n0 1 0\n0 0 1\n" + faces),
             Contains("bad_token.off:4") && Contains("'x1'"));
  CHECK_THAT(error_for("nan.off", head + "0 0 0\n1 0 0\n0 nan 0\n0 0 1\n" + faces),
             Contains("nan.off:5") && Contains("finite"));
  CHECK_THAT(error_for("inf.off", head + "0 0 0\n1 0 0\n0 1 0\n0 0 -inf\n" + faces), Contains("inf.off:6") && Contains("finite"));
  CHECK_THAT(error_for("index.off", head + verts + "3 0 2 1\n3 0 1 4\n3 0 3 2\n3 1 2 3\n"),
             Contains("index.off:8") && Contains("vertex index 4 out of range"));
  CHECK_THAT(error_for("short_face.off", head + verts + "3 0 2 1\n3 0 1\n3 0 3 2\n3 1 2 3\n"),
             Contains("short_face.off:8") && Contains("expected 3 vertex indices, got 2"));
  CHECK_THAT(error_for("counts.off", "OFF\n4 x 6\n" + verts + faces), Contains("counts.off:2") && Contains("face count"));
  CHECK_THAT(error_for("huge.off", "OFF\n99999999 4 6\n" + verts), Contains("huge.off:6") && Contains("vertex 4 of 99999999"));
  CHECK_THAT(error_for("capped.off", "OFF\n999999999999 4 6\n" + verts),
             Contains("capped.off:2") && Contains("999999999999 vertices") && Contains("more than"));
  CHECK_THAT(error_for("extra.off", head + verts + faces + "1 2 3\n"), Contains("extra.off:11") && Contains("end of the file"));
  // Parsed fine but not a valid convex polyhedron: the kernel's reason, prefixed with the file.
  CHECK_THAT(error_for("inward.off", head + verts + "3 0 1 2\n3 0 3 1\n3 0 2 3\n3 1 3 2\n"), Contains("inward.off: "));
}

TEST_CASE("io: writing an OFF never leaves a partial file or destroys the old one", "[io]") {
  TempDir dir;
  const std::string existing = dir.write("old.off", "previous");
  CHECK_THAT(io_error_of([&] { io::write_off(ConvexPolyhedron(), existing); }), Contains("old.off") && Contains("empty"));
  CHECK(slurp(existing) == "previous");
  CHECK_THAT(io_error_of([&] { io::write_off(sample_cube(), dir.file("missing/cube.off")); }), Contains("missing/cube.off"));
  CHECK(dir.listing() == std::vector<std::string>{"old.off"});
}
