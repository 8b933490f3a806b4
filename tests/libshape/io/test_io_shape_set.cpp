// The native .shapes.json format, and reading/writing any format by extension.
#include <catch2/catch.hpp>

#include "ballast/shape/io/atomic_file.h"
#include "ballast/shape/io/shape_set.h"
#include "test_io_support.h"

using namespace ballast;
using namespace ballast::test;
using Catch::Matchers::Contains;
using nlohmann::json;

namespace {

io::ShapeSet sample_set() {
  io::ShapeSet set;
  set.provenance = {{"generator", {{"method", "test"}, {"faces", 12}}}, {"seed", 7}};
  int i = 0;
  for (const ConvexPolyhedron& shape : sample_shapes())
    set.shapes.push_back({"rock_" + std::to_string(i++), shape, {{"form", "test"}, {"index", i}}});
  return set;
}

// A valid one-tetrahedron set as JSON, to be broken one field at a time.
json tetra_set() {
  return {{"format", "ballast-shapes"},
          {"version", 1},
          {"units", "m"},
          {"provenance", json::object()},
          {"shapes",
           {{{"name", "tetra"},
             {"vertices", {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}}},
             {"faces", {{0, 2, 1}, {0, 1, 3}, {0, 3, 2}, {1, 2, 3}}}}}}};
}

}  // namespace

TEST_CASE("io: shape set round trip is bit-exact with names, attributes and provenance", "[io]") {
  TempDir dir;
  const io::ShapeSet set = sample_set();
  const std::string path = dir.file("set.shapes.json");
  io::write_shape_set(set, path);
  const json doc = json::parse(slurp(path));
  CHECK(doc["format"] == "ballast-shapes");
  CHECK(doc["version"] == 1);
  CHECK(doc["units"] == "m");
  CHECK(doc["provenance"]["tool"] == "ballast");
  CHECK(doc["provenance"]["tool_version"] == BALLAST_VERSION);
  CHECK(doc["provenance"].contains("created_utc"));

  const io::ShapeSet back = io::read_shape_set(path);
  CHECK(back.provenance["seed"] == 7);
  CHECK(back.provenance["generator"]["faces"] == 12);
  REQUIRE(back.shapes.size() == set.shapes.size());
  for (size_t i = 0; i < set.shapes.size(); ++i) {
    CHECK(back.shapes[i].name == set.shapes[i].name);
    CHECK(back.shapes[i].attributes == set.shapes[i].attributes);
    CHECK(back.shapes[i].shape.vertices() == set.shapes[i].shape.vertices());
    CHECK(back.shapes[i].shape.faces() == set.shapes[i].shape.faces());
  }
  // Writing what was read gives the same file but for the time stamp, which is kept, so: the same file.
  io::write_shape_set(back, dir.file("again.shapes.json"));
  CHECK(slurp(dir.file("again.shapes.json")) == slurp(path));
}

TEST_CASE("io: shape sets in millimetres are converted to metres", "[io]") {
  TempDir dir;
  const io::ShapeSet set = sample_set();
  io::write_shape_set(set, dir.file("mm.shapes.json"), "mm");
  const json doc = json::parse(slurp(dir.file("mm.shapes.json")));
  CHECK(doc["units"] == "mm");
  const double x_mm = doc["shapes"][0]["vertices"][0][0];
  CHECK(x_mm == Approx(set.shapes[0].shape.vertices()[0].x() * 1000));
  const io::ShapeSet back = io::read_shape_set(dir.file("mm.shapes.json"));
  for (size_t i = 0; i < set.shapes.size(); ++i)
    for (int v = 0; v < set.shapes[i].shape.num_vertices(); ++v)
      CHECK((back.shapes[i].shape.vertices()[v] - set.shapes[i].shape.vertices()[v]).norm() < 1e-15);
}

TEST_CASE("io: malformed shape sets name the file, the shape and the problem", "[io]") {
  TempDir dir;
  auto error_for = [&](const std::string& name, const json& doc) {
    const std::string path = dir.write(name, doc.dump());
    return io_error_of([&] { io::read_shape_set(path); });
  };
  CHECK(io::read_shape_set(dir.write("ok.shapes.json", tetra_set().dump())).shapes.size() == 1);

  json doc = tetra_set();
  doc["format"] = "other-shapes";
  CHECK_THAT(error_for("format.shapes.json", doc), Contains("format.shapes.json") && Contains("\"other-shapes\""));
  doc = tetra_set();
  doc["version"] = 99;
  CHECK_THAT(error_for("v99.shapes.json", doc), Contains("v99.shapes.json") && Contains("version 99 is newer"));
  doc = tetra_set();
  doc["units"] = "inch";
  CHECK_THAT(error_for("units.shapes.json", doc), Contains("units.shapes.json") && Contains("\"inch\", expected \"m\" or \"mm\""));
  doc = tetra_set();
  doc.erase("shapes");
  CHECK_THAT(error_for("noshapes.shapes.json", doc), Contains("noshapes.shapes.json") && Contains("missing \"shapes\""));
  doc = tetra_set();
  doc["shapes"][0]["vertices"][2] = {0, 1};
  CHECK_THAT(error_for("vertex.shapes.json", doc), Contains("vertex.shapes.json: shape 0 ('tetra'): vertex 2"));
  doc = tetra_set();
  doc["shapes"][0]["faces"][3][1] = 4;
  CHECK_THAT(error_for("index.shapes.json", doc), Contains("index.shapes.json: shape 0 ('tetra'): face 3") && Contains("index 4"));
  doc = tetra_set();
  doc["shapes"].push_back(doc["shapes"][0]);
  doc["shapes"][1]["name"] = "rock_0001";
  doc["shapes"][1]["faces"][0] = {0, 1, 2};  // flipped: no longer closed and outward
  CHECK_THAT(error_for("geometry.shapes.json", doc), Contains("geometry.shapes.json: shape 1 ('rock_0001'): "));
  const std::string truncated = dir.write("cut.shapes.json", tetra_set().dump().substr(0, 40));
  CHECK_THAT(io_error_of([&] { io::read_shape_set(truncated); }), Contains("cut.shapes.json") && Contains("not valid JSON"));
  const std::string empty = dir.write("empty.shapes.json", "");
  CHECK_THAT(io_error_of([&] { io::read_shape_set(empty); }), Contains("empty.shapes.json") && Contains("not valid JSON"));
}

TEST_CASE("io: read_shapes_any and write_shapes_any dispatch on the extension", "[io]") {
  TempDir dir;
  const io::ShapeSet set = sample_set();
  io::ShapeSet one;
  one.shapes.push_back(set.shapes[1]);

  for (const char* name : {"one.off", "one.obj", "one.stl", "ONE.OFF"}) {
    const std::string path = dir.file(name);
    io::write_shapes_any(one, path);
    const io::ShapeSet back = io::read_shapes_any(path);
    REQUIRE(back.shapes.size() == 1);
    CHECK(back.provenance["source"] == path);
    CHECK(back.shapes[0].attributes["source_file"] == path);
    CHECK(back.shapes[0].name == std::filesystem::path(name).stem().string());
    CHECK(back.shapes[0].shape.num_faces() == one.shapes[0].shape.num_faces());
  }
  io::write_shapes_any(set, dir.file("all.txt"));
  const io::ShapeSet yade = io::read_shapes_any(dir.file("all.txt"));
  REQUIRE(yade.shapes.size() == 3);
  CHECK(yade.shapes[2].name == "yade_2");
  CHECK(yade.shapes[2].attributes["yade_id"] == 2);
  CHECK(identical_geometry(yade.shapes[2].shape, set.shapes[2].shape));

  io::write_shapes_any(set, dir.file("all.shapes.json"));
  CHECK(io::read_shapes_any(dir.file("all.shapes.json")).shapes.size() == 3);

  CHECK_THAT(io_error_of([&] { io::write_shapes_any(set, dir.file("three.off")); }),
             Contains("three.off") && Contains("the set has 3"));
  CHECK_THAT(io_error_of([&] { io::read_shapes_any(dir.file("rock.ply")); }),
             Contains("rock.ply") && Contains("unknown extension '.ply'") && Contains(".shapes.json, .off, .obj, .stl, .txt"));
  CHECK_THAT(io_error_of([&] { io::write_shapes_any(set, dir.file("set.json")); }), Contains("set.json") && Contains("'.json'"));
  CHECK_THAT(io_error_of([&] { io::write_shape_set(set, dir.file("km.shapes.json"), "km"); }), Contains("km.shapes.json"));
  CHECK(dir.listing() == std::vector<std::string>{"ONE.OFF", "all.shapes.json", "all.txt", "one.obj", "one.off", "one.stl"});
}
