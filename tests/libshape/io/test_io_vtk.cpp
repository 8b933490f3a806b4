// VTK XML output: structure, counts and exact numbers (ParaView itself is not available to tests).
#include <catch2/catch.hpp>

#include <sstream>

#include "ballast/shape/io/vtk.h"
#include "test_io_support.h"

using namespace ballast;
using namespace ballast::test;
using Catch::Matchers::Contains;

namespace {

// The whitespace-separated values of the DataArray named `name`.
std::vector<std::string> array_values(const std::string& xml, const std::string& name) {
  const size_t at = xml.find("Name=\"" + name + "\"");
  if (at == std::string::npos) return {};
  const size_t begin = xml.find('>', at) + 1, end = xml.find("</DataArray>", begin);
  std::istringstream in(xml.substr(begin, end - begin));
  std::vector<std::string> values;
  for (std::string v; in >> v;) values.push_back(v);
  return values;
}

}  // namespace

TEST_CASE("io: write_vtp writes every polyhedron as polygons with per-face body data", "[io]") {
  TempDir dir;
  const auto shapes = sample_shapes();
  const std::vector<int> ids{10, 20, 30};
  const std::string path = dir.file("pack.vtp");
  io::write_vtp(shapes, path, &ids);
  const std::string xml = slurp(path);

  int points = 0, faces = 0, corners = 0;
  for (const auto& s : shapes) {
    points += s.num_vertices();
    faces += s.num_faces();
    for (int f = 0; f < s.num_faces(); ++f) corners += static_cast<int>(s.face(f).size());
  }
  CHECK_THAT(xml, Contains("<VTKFile type=\"PolyData\" version=\"0.1\" byte_order=\"LittleEndian\">"));
  CHECK_THAT(xml, Contains("NumberOfPoints=\"" + std::to_string(points) + "\""));
  CHECK_THAT(xml, Contains("NumberOfPolys=\"" + std::to_string(faces) + "\""));
  CHECK_THAT(xml, Contains("type=\"Float64\" Name=\"Points\" NumberOfComponents=\"3\""));

  const auto xyz = array_values(xml, "Points");
  REQUIRE(xyz.size() == 3 * static_cast<size_t>(points));
  CHECK(std::stod(xyz[3 * 8 + 1]) == shapes[1].vertices()[0].y());  // full precision, second body's first vertex
  const auto connectivity = array_values(xml, "connectivity");
  const auto offsets = array_values(xml, "offsets");
  CHECK(connectivity.size() == static_cast<size_t>(corners));
  REQUIRE(offsets.size() == static_cast<size_t>(faces));
  CHECK(offsets.back() == std::to_string(corners));
  CHECK(std::stoll(connectivity[shapes[0].face_indices().size()]) == 8 + shapes[1].face(0)[0]);  // offset by body 0's points
  const auto body = array_values(xml, "body_id");
  REQUIRE(body.size() == static_cast<size_t>(faces));
  CHECK(body.front() == "10");
  CHECK(body.back() == "30");
  const auto volume = array_values(xml, "volume_m3");
  REQUIRE(volume.size() == static_cast<size_t>(faces));
  CHECK(std::stod(volume.back()) == shapes[2].volume());

  // Without ids the body index is used; a size mismatch is refused before anything is written.
  io::write_vtp(shapes, dir.file("plain.vtp"));
  CHECK(array_values(slurp(dir.file("plain.vtp")), "body_id").back() == "2");
  const std::vector<int> two{1, 2};
  CHECK_THAT(io_error_of([&] { io::write_vtp(shapes, dir.file("bad.vtp"), &two); }), Contains("bad.vtp") && Contains("2 ids for 3"));
  io::write_vtp({}, dir.file("empty.vtp"));
  CHECK_THAT(slurp(dir.file("empty.vtp")), Contains("NumberOfPoints=\"0\""));
  CHECK(dir.listing() == std::vector<std::string>{"empty.vtp", "pack.vtp", "plain.vtp"});
}

TEST_CASE("io: write_pvd lists the series with escaped file names", "[io]") {
  TempDir dir;
  io::write_pvd({{0.0, "frames/f_0000.vtp"}, {0.05, "frames/a&b.vtp"}}, dir.file("series.pvd"));
  const std::string xml = slurp(dir.file("series.pvd"));
  CHECK_THAT(xml, Contains("<VTKFile type=\"Collection\" version=\"0.1\""));
  CHECK_THAT(xml, Contains("<DataSet timestep=\"0\" group=\"\" part=\"0\" file=\"frames/f_0000.vtp\"/>"));
  CHECK_THAT(xml, Contains("timestep=\"0.05\"") && Contains("file=\"frames/a&amp;b.vtp\""));
}
