// Robustness of the scan conversion (issue 3): each bad input gives a clear error naming the file,
// or a warning and a correct result; never a crash.
#include <catch2/catch.hpp>
#include <cmath>
#include <cstring>
#include <fstream>
#include <sstream>

#include "ballast/shape/io/io_error.h"
#include "convert_support.h"

using namespace ballast;

namespace {

bool has_warning(const scan::ConvertResult& r, const std::string& word) {
  for (const auto& w : r.record["warnings"])
    if (w.get<std::string>().find(word) != std::string::npos) return true;
  return false;
}

scan::ConvertResult convert(const std::string& path, const std::string& units = "auto") {
  scan::ConvertOptions opt;
  opt.units = units;
  return scan::convert_scan(path, opt);
}

void check_correct(const scan::ConvertResult& r, const scan::SyntheticScan& s) {
  INFO("fitted " << r.polyhedron.num_faces() << " faces of " << s.truth.num_faces() << ", volume error "
                 << test::volume_error(r, s) * 100 << " %");
  CHECK(r.polyhedron.num_faces() == s.truth.num_faces());
  CHECK(test::volume_error(r, s) <= 0.01);
}

std::string ascii_stl(const scan::TriangleMesh& m) {
  std::ostringstream o;
  o.precision(9);
  o << "solid test\n";
  for (const auto& t : m.triangles) {
    o << " facet normal 0 0 0\n  outer loop\n";
    for (int v : t) o << "   vertex " << m.vertices[v].x() << ' ' << m.vertices[v].y() << ' ' << m.vertices[v].z() << "\n";
    o << "  endloop\n endfacet\n";
  }
  o << "endsolid test\n";
  return o.str();
}

std::string ascii_off(const scan::TriangleMesh& m) {
  std::ostringstream o;
  o.precision(9);
  o << "OFF\n" << m.vertices.size() << ' ' << m.triangles.size() << " 0\n";
  for (const Vec3& v : m.vertices) o << v.x() << ' ' << v.y() << ' ' << v.z() << "\n";
  for (const auto& t : m.triangles) o << "3 " << t[0] << ' ' << t[1] << ' ' << t[2] << "\n";
  return o.str();
}

// An ascii PLY with extra vertex properties (normals, colours) and an extra element, line ends `eol`.
std::string ascii_ply(const scan::TriangleMesh& m, const std::string& eol) {
  std::ostringstream h, b;
  h << "ply" << eol << "format ascii 1.0" << eol << "comment made by the tests" << eol << "element vertex " << m.vertices.size() << eol
    << "property float x" << eol << "property float y" << eol << "property float z" << eol << "property float nx" << eol
    << "property float ny" << eol << "property float nz" << eol << "property uchar red" << eol << "property uchar green" << eol
    << "property uchar blue" << eol << "element face " << m.triangles.size() << eol << "property list uchar int vertex_indices" << eol
    << "element material 1" << eol << "property float shininess" << eol << "end_header" << eol;
  b.precision(9);
  for (const Vec3& v : m.vertices) b << v.x() << ' ' << v.y() << ' ' << v.z() << " 0 0 1 200 100 50\n";
  for (const auto& t : m.triangles) b << "3 " << t[0] << ' ' << t[1] << ' ' << t[2] << "\n";
  b << "0.5\n";
  return h.str() + b.str();
}

}  // namespace

TEST_CASE("convert: every mesh format reads to the same rock", "[convert]") {
  test::TempDir dir;
  const auto s = test::synthetic(31, 10, scan::ScanForm::Equant, 8000, 0.003);
  scan::write_binary_stl(s.mesh, dir.file("a.stl"));
  scan::write_binary_ply(s.mesh, dir.file("a.ply"));
  scan::write_ascii_obj(s.mesh, dir.file("a.obj"));
  dir.write("b.stl", ascii_stl(s.mesh));
  dir.write("a.off", ascii_off(s.mesh));
  dir.write("b.ply", ascii_ply(s.mesh, "\n"));
  for (const char* name : {"a.stl", "a.ply", "a.obj", "b.stl", "a.off", "b.ply"}) {
    INFO(name);
    const auto r = convert(dir.file(name));
    CHECK(r.record["triangles"].get<int>() == static_cast<int>(s.mesh.triangles.size()));
    CHECK(r.record["holes"].get<int>() == 0);
    CHECK(r.record["closed"].get<bool>());
    check_correct(r, s);
  }
}

TEST_CASE("convert: truncated and corrupt files are clear errors", "[convert]") {
  test::TempDir dir;
  const auto s = test::synthetic(32, 9, scan::ScanForm::Equant, 4000, 0.003);
  scan::write_binary_stl(s.mesh, dir.file("full.stl"));
  scan::write_binary_ply(s.mesh, dir.file("full.ply"));
  const std::string stl = test::slurp(dir.file("full.stl")), ply = test::slurp(dir.file("full.ply"));
  dir.write("cut.stl", stl.substr(0, stl.size() / 2 + 7));
  dir.write("cut.ply", ply.substr(0, ply.size() / 2));
  dir.write("tiny.stl", stl.substr(0, 40));
  std::string garbage(5000, '\0');
  for (size_t i = 0; i < garbage.size(); ++i) garbage[i] = static_cast<char>((i * 2654435761u) >> 13);
  dir.write("garbage.ply", "ply\nformat binary_little_endian 1.0\nelement vertex 100000\nproperty float x\nproperty float y\n"
                           "property float z\nelement face 200000\nproperty list uchar int vertex_indices\nend_header\n" + garbage);
  dir.write("noise.obj", garbage);
  dir.write("header_only.ply", "ply\nformat ascii 1.0\nelement vertex 3\n");
  for (const char* name : {"cut.stl", "cut.ply", "tiny.stl", "garbage.ply", "noise.obj", "header_only.ply", "missing.stl"}) {
    INFO(name);
    try {
      convert(dir.file(name));
      FAIL("no error for " << name);
    } catch (const io::IoError& e) {
      CHECK(std::string(e.what()).find(name) != std::string::npos);
    }
  }
}

TEST_CASE("convert: a binary STL whose header lies about its triangle count", "[convert]") {
  test::TempDir dir;
  const auto s = test::synthetic(33, 11, scan::ScanForm::Flat, 6000, 0.003);
  scan::write_binary_stl(s.mesh, dir.file("x.stl"));
  std::string bytes = test::slurp(dir.file("x.stl"));
  for (uint32_t lie : {0u, 7u, 4000000000u}) {
    std::memcpy(bytes.data() + 80, &lie, 4);
    dir.write("lie.stl", bytes);
    const auto r = convert(dir.file("lie.stl"));
    CHECK(has_warning(r, "header says"));
    check_correct(r, s);
  }
}

TEST_CASE("convert: empty meshes are clear errors", "[convert]") {
  test::TempDir dir;
  dir.write("empty.stl", "");
  dir.write("zero.stl", std::string(80, ' ') + std::string(4, '\0'));
  dir.write("comments.obj", "# nothing here\n");
  dir.write("none.off", "OFF\n0 0 0\n");
  dir.write("flat.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nf 1 2 3\nf 2 4 3\n");
  dir.write("empty.xyz", "# x y z\n");
  for (const char* name : {"empty.stl", "zero.stl", "comments.obj", "none.off", "flat.obj", "empty.xyz"}) {
    INFO(name);
    CHECK_THROWS_AS(convert(dir.file(name)), io::IoError);
  }
}

TEST_CASE("convert: NaN coordinates are dropped with a warning", "[convert]") {
  test::TempDir dir;
  auto s = test::synthetic(34, 12, scan::ScanForm::Equant, 8000, 0.003);
  scan::TriangleMesh m = s.mesh;
  m.vertices.push_back(Vec3::Constant(std::nan("")));
  const int bad = static_cast<int>(m.vertices.size()) - 1;
  m.triangles.push_back({0, 1, bad});
  m.triangles.push_back({bad, 2, 3});
  scan::write_ascii_obj(m, dir.file("nan.obj"));
  scan::write_binary_stl(m, dir.file("nan.stl"));
  for (const char* name : {"nan.obj", "nan.stl"}) {
    INFO(name);
    const auto r = convert(dir.file(name));
    CHECK(has_warning(r, "NaN"));
    check_correct(r, s);
  }
}

TEST_CASE("convert: open and non-manifold meshes are reported and still fitted", "[convert]") {
  test::TempDir dir;
  const auto s = test::synthetic(35, 14, scan::ScanForm::Equant, 15000, 0.003, 2);
  scan::write_binary_ply(s.mesh, dir.file("open.ply"));
  const auto r = convert(dir.file("open.ply"));
  CHECK(r.record["holes"].get<int>() == 2);
  CHECK_FALSE(r.record["closed"].get<bool>());
  CHECK(r.record["volume_scan_m3"].is_null());
  check_correct(r, s);

  const auto t = test::synthetic(36, 13, scan::ScanForm::Equant, 15000, 0.003);
  scan::TriangleMesh m = t.mesh;
  // A fin: a third triangle on an existing edge, its apex just inside the rock.
  const auto& e = m.triangles[100];
  const Vec3 apex = (m.vertices[e[0]] + m.vertices[e[1]]) / 2 + 0.01 * (t.truth.centroid() - m.vertices[e[0]]);
  m.vertices.push_back(apex);
  m.triangles.push_back({e[0], e[1], static_cast<int>(m.vertices.size()) - 1});
  scan::write_binary_stl(m, dir.file("fin.stl"));
  const auto q = convert(dir.file("fin.stl"));
  CHECK(q.record["nonmanifold_edges"].get<int>() == 1);
  check_correct(q, t);
}

TEST_CASE("convert: flipped normals and duplicate faces are repaired", "[convert]") {
  test::TempDir dir;
  const auto s = test::synthetic(37, 15, scan::ScanForm::Elongated, 12000, 0.003);
  scan::TriangleMesh m = s.mesh;
  for (size_t t = 0; t < m.triangles.size(); t += 7) std::swap(m.triangles[t][1], m.triangles[t][2]);
  scan::write_binary_stl(m, dir.file("flipped.stl"));
  const auto r = convert(dir.file("flipped.stl"));
  CHECK(has_warning(r, "re-oriented"));
  CHECK(r.record["closed"].get<bool>());
  CHECK(std::abs(r.record["volume_scan_m3"].get<double>() - s.truth.volume()) < 0.02 * s.truth.volume());
  check_correct(r, s);

  // Every triangle inside out: the scan volume must still come out positive.
  scan::TriangleMesh inside_out = s.mesh;
  for (auto& t : inside_out.triangles) std::swap(t[1], t[2]);
  scan::write_binary_ply(inside_out, dir.file("inside_out.ply"));
  CHECK(convert(dir.file("inside_out.ply")).record["volume_scan_m3"].get<double>() > 0);

  scan::TriangleMesh d = s.mesh;
  const size_t n = d.triangles.size();
  for (size_t t = 0; t < n; t += 10) d.triangles.push_back(d.triangles[t]);
  for (size_t t = 5; t < n; t += 10) d.triangles.push_back({d.triangles[t][0], d.triangles[t][2], d.triangles[t][1]});
  scan::write_binary_ply(d, dir.file("dup.ply"));
  const auto q = convert(dir.file("dup.ply"));
  CHECK(has_warning(q, "duplicate"));
  CHECK(q.record["nonmanifold_edges"].get<int>() == 0);
  CHECK(q.record["closed"].get<bool>());
  check_correct(q, s);
}

TEST_CASE("convert: PLY headers with CR-only or CRLF line ends", "[convert]") {
  test::TempDir dir;
  const auto s = test::synthetic(38, 9, scan::ScanForm::Equant, 6000, 0.003);
  scan::write_binary_ply(s.mesh, dir.file("lf.ply"));
  std::string bytes = test::slurp(dir.file("lf.ply"));
  const size_t body = bytes.find("end_header\n") + 11;
  std::string header = bytes.substr(0, body);
  for (const std::string eol : {"\r", "\r\n"}) {
    std::string h;
    for (char c : header) h += c == '\n' ? eol : std::string(1, c);
    dir.write("cr.ply", h + bytes.substr(body));
    const auto r = convert(dir.file("cr.ply"));
    CHECK(has_warning(r, "CR"));
    check_correct(r, s);
  }
  dir.write("cr_ascii.ply", ascii_ply(s.mesh, "\r"));
  check_correct(convert(dir.file("cr_ascii.ply")), s);
}

TEST_CASE("convert: a point cloud with 5 % outliers", "[convert]") {
  test::TempDir dir;
  const auto s = test::synthetic(39, 10, scan::ScanForm::Equant, 30000, 0.002);
  Rng rng(5);
  std::ostringstream xyz;
  xyz.precision(9);
  xyz << "# x y z\n";
  const double r_eq = s.truth.r_eq();
  const size_t n = s.mesh.vertices.size();
  // An outlier: a random vertex thrown 0.12-0.52 r_eq in a random direction (one draw per statement:
  // the operands of + and * have no order).
  auto outlier = [&](Rng& r) {
    const size_t at = static_cast<size_t>(uniform01(r) * n);
    const Vec3 direction = random_unit_vector(r);
    const double length = 0.4 * r_eq * (0.3 + uniform01(r));
    return Vec3(s.mesh.vertices[at] + length * direction);
  };
  for (const Vec3& v : s.mesh.vertices) xyz << v.x() << ' ' << v.y() << ' ' << v.z() << "\n";
  for (size_t i = 0; i < n / 20; ++i) {
    const Vec3 v = outlier(rng);
    xyz << v.x() << ' ' << v.y() << ' ' << v.z() << "\n";
  }
  dir.write("cloud.xyz", xyz.str());
  const auto r = convert(dir.file("cloud.xyz"));
  // Outliers are removed if they lie apart from the surface; those thrown along it stay. Every one
  // farther than 0.2 r_eq from the surface goes, and no more than were added.
  int far = 0;
  {
    Rng again(5);
    for (size_t i = 0; i < n / 20; ++i) {
      const Vec3 v = outlier(again);
      far += scan::distance_to_boundary(s.truth, v) > 0.2 * r_eq ? 1 : 0;
    }
  }
  const int removed = r.record["outliers_removed"].get<int>();
  INFO(removed << " removed of " << n / 20 << " added, " << far << " of them farther than 0.2 r_eq from the surface");
  CHECK(removed >= far);
  CHECK(removed <= static_cast<int>(n / 20));
  CHECK(far > static_cast<int>(n / 80));
  CHECK(r.record["outlier_distance_rel"]["max"].get<double>() > 0.2);
  CHECK(r.record["outlier_distance_rel"]["min"].get<double>() <= r.record["outlier_distance_rel"]["median"].get<double>());
  CHECK(r.record["triangles"].is_null());
  CHECK(r.polyhedron.num_faces() == s.truth.num_faces());
  CHECK(test::volume_error(r, s) <= 0.03);

  // The same points as PCD and as a PLY without faces.
  std::ostringstream pcd;
  pcd.precision(9);
  pcd << "# .PCD v0.7\nVERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH " << n << "\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS "
      << n << "\nDATA ascii\n";
  for (const Vec3& v : s.mesh.vertices) pcd << v.x() << ' ' << v.y() << ' ' << v.z() << "\n";
  dir.write("cloud.pcd", pcd.str());
  const auto p = convert(dir.file("cloud.pcd"));
  CHECK(p.polyhedron.num_faces() == s.truth.num_faces());
  CHECK(test::volume_error(p, s) <= 0.03);
  scan::TriangleMesh points = s.mesh;
  points.triangles.clear();
  scan::write_binary_ply(points, dir.file("points.ply"));
  const auto q = convert(dir.file("points.ply"));
  CHECK(q.record["points"].get<int>() > 0);
  CHECK(q.polyhedron.num_faces() == s.truth.num_faces());
}

TEST_CASE("convert: units, inferred or given, and a scan in the wrong unit", "[convert]") {
  test::TempDir dir;
  const auto s = test::synthetic(40, 10, scan::ScanForm::Equant, 6000, 0.003);
  scan::write_binary_stl(s.mesh, dir.file("mm.stl"), 1000.0);
  const auto r = convert(dir.file("mm.stl"));
  CHECK(r.record["units"] == "mm");
  CHECK(r.record["units_inferred"].get<bool>());
  CHECK(has_warning(r, "millimetres"));
  check_correct(r, s);
  const auto given = convert(dir.file("mm.stl"), "mm");
  CHECK_FALSE(given.record["units_inferred"].get<bool>());
  check_correct(given, s);

  // A "30 m rock": metres forced on a file that is really in millimetres (or a 30 m boulder).
  Rng rng(1);
  scan::SyntheticScanSpec spec;
  spec.r_eq_m = 12.0;
  spec.faces = 9;
  spec.triangles = 6000;
  const auto big = scan::make_synthetic_scan(rng, spec);
  scan::write_binary_stl(big.mesh, dir.file("big.stl"));
  const auto forced = convert(dir.file("big.stl"), "m");
  CHECK(has_warning(forced, "implausible size"));
  CHECK(forced.polyhedron.num_faces() == 9);
  const auto inferred = convert(dir.file("big.stl"));
  CHECK(inferred.record["units"] == "mm");
  CHECK(std::abs(inferred.polyhedron.volume() - big.truth.volume() * 1e-9) < 0.01 * big.truth.volume() * 1e-9);
}
