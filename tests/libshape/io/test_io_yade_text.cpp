// Yade textPolyhedra: round trips, the peer pack, errors.
#include <catch2/catch.hpp>

#include <filesystem>

#include "ballast/shape/io/yade_text.h"
#include "test_io_support.h"
#include "test_resources.h"

using namespace ballast;
using namespace ballast::test;
using Catch::Matchers::Contains;

TEST_CASE("io: Yade text round trip is bit-exact and keeps ids", "[io]") {
  TempDir dir;
  std::vector<io::YadeBody> bodies;
  int id = 30;
  for (const ConvexPolyhedron& shape : sample_shapes()) bodies.push_back({id++, shape});
  const std::string path = dir.file("pack.txt");
  io::write_yade_text(bodies, path);
  // ymport.textPolyhedra fails on blank lines; every line must have a token.
  const std::string text = slurp(path);
  CHECK(text.find("\n\n") == std::string::npos);
  CHECK(text.rfind("#", 0) == 0);

  const auto back = io::read_yade_text(path);
  REQUIRE(back.size() == bodies.size());
  for (size_t i = 0; i < bodies.size(); ++i) {
    CHECK(back[i].id == bodies[i].id);
    CHECK(identical_geometry(back[i].shape, bodies[i].shape));
  }
}

TEST_CASE("io: Yade text reads the peer pack of 88 rocks", "[io]") {
  const auto pack = test::shared_path("peers/pack_hummel_yade.txt");
  if (!pack) return;
  const std::string path = pack->string();
  const auto bodies = io::read_yade_text(path);
  CHECK(bodies.size() == 88);
  double volume = 0.0;
  for (const auto& b : bodies) {
    volume += b.shape.volume();
    CHECK(b.shape.r_eq() > 0.005);
    CHECK(b.shape.r_eq() < 0.025);
  }
  CHECK(volume > 0.0);
  CHECK(bodies.front().id == 30);
  CHECK(bodies.front().shape.num_vertices() == 18);
}

TEST_CASE("io: malformed Yade text files give path:line and what was expected", "[io]") {
  TempDir dir;
  auto error_for = [&](const std::string& name, const std::string& text) {
    const std::string path = dir.write(name, text);
    return io_error_of([&] { io::read_yade_text(path); });
  };
  const std::string tetra = "7 4 4\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n0 2 1\n0 1 3\n0 3 2\n1 2 3\n";
  CHECK(io::read_yade_text(dir.write("empty.txt", "")).empty());
  CHECK(io::read_yade_text(dir.write("ok.txt", "# header\n" + tetra + tetra)).size() == 2);
  CHECK_THAT(error_for("three.txt", "# header\n5 3 1\n0 0 0\n1 0 0\n0 1 0\n0 1 2\n"),
             Contains("three.txt:2") && Contains("polyhedron 5 has 3 vertices, expected at least 4"));
  CHECK_THAT(error_for("cut.txt", tetra + "8 4 4\n0 0 0\n1 0 0\n"),
             Contains("cut.txt:12") && Contains("unexpected end of file") && Contains("polyhedron 8"));
  CHECK_THAT(error_for("faces_cut.txt", tetra.substr(0, tetra.size() - 6)),
             Contains("faces_cut.txt:8") && Contains("face 3 of the 4 of polyhedron 7"));
  CHECK_THAT(error_for("header.txt", "7 4\n"), Contains("header.txt:1") && Contains("'id nvertices nfaces'"));
  CHECK_THAT(error_for("coords.txt", "7 4 4\n0 0 0\n1 0 0\n0 1\n0 0 1\n"), Contains("coords.txt:4: expected 3 coordinates, got 2"));
  CHECK_THAT(error_for("nan.txt", "7 4 4\n0 0 0\n1 0 0\n0 1 nan\n"), Contains("nan.txt:4") && Contains("finite"));
  CHECK_THAT(error_for("index.txt", "7 4 4\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n0 2 4\n"),
             Contains("index.txt:6") && Contains("vertex index 4 out of range"));
  CHECK_THAT(error_for("flat.txt", "9 4 1\n0 0 0\n1 0 0\n0 1 0\n1 1 0\n0 1 2\n"),
             Contains("flat.txt:1: polyhedron 9: ") && Contains("coplanar"));
}
