#include "ballast/shape/scan/read_mesh.h"

#include <assimp/Importer.hpp>
#include <assimp/postprocess.h>
#include <assimp/scene.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <array>
#include <filesystem>
#include <sstream>

#include "ballast/shape/io/atomic_file.h"
#include "ballast/shape/io/input_file.h"
#include "ballast/shape/io/number_text.h"
#include "ballast/shape/io/obj.h"
#include "ballast/shape/io/off.h"
#include "ballast/shape/io/stl.h"
#include "ballast/shape/scan/read_pcd.h"
#include "ballast/shape/scan/read_point_cloud.h"

namespace ballast::scan {
namespace {

std::string lower_extension(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  if (!ext.empty()) ext.erase(0, 1);
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  return ext;
}

io::IoError error(const std::string& path, const std::string& what) { return io::IoError(path + ": " + what); }

// Binary STL: 80-byte header, uint32 count, 50 bytes per triangle. The size decides the count when
// the header disagrees (some exporters write 0 or a stale count); a size that is not 84 + 50 n is a
// truncated or corrupt file.
void check_binary_stl(const std::string& path, std::string& bytes, std::vector<std::string>& warnings) {
  if (bytes.size() < 84) throw error(path, "truncated binary STL: " + std::to_string(bytes.size()) + " bytes, expected at least 84 (header and triangle count)");
  uint32_t declared;
  std::memcpy(&declared, bytes.data() + 80, 4);
  const size_t body = bytes.size() - 84;
  if (84 + 50ull * declared == bytes.size()) return;
  if (body % 50 != 0)
    throw error(path, "truncated or corrupt binary STL: header says " + std::to_string(declared) + " triangles (" +
                          std::to_string(84 + 50ull * declared) + " bytes), the file has " + std::to_string(bytes.size()) +
                          " bytes, which is not 84 + 50 n");
  const uint32_t actual = static_cast<uint32_t>(body / 50);
  warnings.push_back("binary STL header says " + std::to_string(declared) + " triangles but the file holds " +
                     std::to_string(actual) + "; read " + std::to_string(actual));
  std::memcpy(bytes.data() + 80, &actual, 4);
}

bool looks_like_ascii_stl(const std::string& bytes) {
  if (bytes.compare(0, 5, "solid") != 0) return false;
  const size_t probe = std::min<size_t>(bytes.size(), 4096);
  return bytes.substr(0, probe).find("facet") != std::string::npos || bytes.size() < 84;
}

// PLY headers must end their lines in LF for assimp; CR-only (old Mac) and CRLF headers are rewritten.
// The binary body after "end_header" is left byte for byte.
void normalise_ply_header(const std::string& path, std::string& bytes, std::vector<std::string>& warnings) {
  if (bytes.compare(0, 3, "ply") != 0) throw error(path, "not a PLY file: expected 'ply' as the first line");
  const size_t end = bytes.find("end_header");
  if (end == std::string::npos || end > 1 << 20) throw error(path, "PLY header without 'end_header'");
  size_t body = end + 10;
  std::string header = bytes.substr(0, body);
  bool changed = false;
  if (header.find('\r') != std::string::npos) {
    std::string fixed;
    for (size_t i = 0; i < header.size(); ++i) {
      if (header[i] == '\r') {
        fixed += '\n';
        if (i + 1 < header.size() && header[i + 1] == '\n') ++i;
      } else {
        fixed += header[i];
      }
    }
    header = fixed;
    changed = true;
  }
  // The terminator after end_header.
  if (body < bytes.size() && bytes[body] == '\r') {
    ++body;
    if (body < bytes.size() && bytes[body] == '\n') ++body;
    changed = true;
  } else if (body < bytes.size() && bytes[body] == '\n') {
    ++body;
  }
  if (changed) {
    warnings.push_back("PLY header lines end in CR or CRLF; read as LF");
    bytes = header + "\n" + bytes.substr(body);
  }
}

// PLY, read here rather than by assimp (which reads past the end of a truncated binary body, and
// aborts on face indices out of range): the header's elements and properties, then every record,
// list counts included, checked against the bytes present before anything is allocated for it. The
// "vertex" element gives x, y, z; the "face" element's list "vertex_indices" (or "vertex_index") the
// polygons; other elements and properties are skipped. Any numeric type is read, in either byte order.
io::PolygonMesh read_ply(const std::string& path, const std::string& bytes, std::vector<std::string>& warnings) {
  const size_t end = bytes.find("end_header\n");
  const size_t body = end + 11;
  enum Type { Int8, Uint8, Int16, Uint16, Int32, Uint32, Float32, Float64 };
  struct Property {
    std::string name;
    Type type = Float32;
    bool list = false;
    Type count_type = Uint8;
  };
  struct Element {
    std::string name;
    uint64_t count = 0;
    std::vector<Property> properties;
  };
  auto type_of = [&](const std::string& t) {
    if (t == "char" || t == "int8") return Int8;
    if (t == "uchar" || t == "uint8") return Uint8;
    if (t == "short" || t == "int16") return Int16;
    if (t == "ushort" || t == "uint16") return Uint16;
    if (t == "int" || t == "int32") return Int32;
    if (t == "uint" || t == "uint32") return Uint32;
    if (t == "float" || t == "float32") return Float32;
    if (t == "double" || t == "float64") return Float64;
    throw error(path, "PLY header: unknown property type '" + t.substr(0, 40) + "'");
  };
  constexpr int kSize[] = {1, 1, 2, 2, 4, 4, 4, 8};
  std::istringstream header(bytes.substr(0, end));
  std::string line, format;
  std::vector<Element> elements;
  while (std::getline(header, line)) {
    std::istringstream words(line);
    std::string key;
    words >> key;
    if (key == "format") {
      words >> format;
    } else if (key == "element") {
      Element e;
      long long count = -1;
      words >> e.name >> count;
      if (!words || count < 0) throw error(path, "PLY header: bad element line '" + line.substr(0, 80) + "'");
      // Capped here, so that the sums and products below cannot overflow.
      io::check_claimed_count(path, static_cast<uint64_t>(count), "'" + e.name + "' elements", 0, 0);
      e.count = static_cast<uint64_t>(count);
      elements.push_back(e);
    } else if (key == "property") {
      if (elements.empty()) throw error(path, "PLY header: property before any element");
      std::string type;
      words >> type;
      Property prop;
      if (type == "list") {
        std::string count_type, item_type;
        words >> count_type >> item_type;
        prop.list = true;
        prop.count_type = type_of(count_type);
        prop.type = type_of(item_type);
        if (prop.count_type == Float32 || prop.count_type == Float64)
          throw error(path, "PLY header: a list's count type is '" + count_type + "', expected an integer type");
      } else {
        prop.type = type_of(type);
      }
      words >> prop.name;
      elements.back().properties.push_back(prop);
    }
  }
  if (elements.size() > 1000) throw error(path, "PLY header: " + std::to_string(elements.size()) + " elements, expected at most 1000");
  for (const auto& e : elements)
    if (e.properties.size() > 1000)
      throw error(path, "PLY header: element '" + e.name + "' has " + std::to_string(e.properties.size()) +
                            " properties, expected at most 1000");
  const bool ascii = format == "ascii";
  if (!ascii && format != "binary_little_endian" && format != "binary_big_endian")
    throw error(path, "PLY header: unknown format '" + format.substr(0, 40) +
                          "', expected ascii, binary_little_endian or binary_big_endian");
  const bool big = format == "binary_big_endian";

  // One value at a time, from the binary body or from the ascii body's tokens (records need not be
  // one per line).
  size_t at = body;
  auto truncated = [&](const Element& e, uint64_t r) {
    return error(path, std::string("truncated ") + (ascii ? "ascii" : "binary") + " PLY: element '" + e.name +
                           "' record " + std::to_string(r) + " of " + std::to_string(e.count) +
                           " runs past the end of the file");
  };
  auto next_value = [&](Type t, const Element& e, uint64_t r) -> double {
    if (ascii) {
      while (at < bytes.size() && std::isspace(static_cast<unsigned char>(bytes[at]))) ++at;
      size_t stop = at;
      while (stop < bytes.size() && !std::isspace(static_cast<unsigned char>(bytes[stop]))) ++stop;
      if (stop == at) throw truncated(e, r);
      const std::string_view token(bytes.data() + at, stop - at);
      at = stop;
      const auto v = io::parse_double(token);
      if (!v) throw error(path, "ascii PLY: element '" + e.name + "' record " + std::to_string(r) +
                                    ": expected a number, got '" + std::string(token.substr(0, 40)) + "'");
      return *v;
    }
    const int n = kSize[t];
    if (bytes.size() - at < static_cast<size_t>(n)) throw truncated(e, r);
    unsigned char b[8];
    for (int k = 0; k < n; ++k) b[k] = static_cast<unsigned char>(bytes[at + (big ? n - 1 - k : k)]);
    at += static_cast<size_t>(n);
    switch (t) {
      case Int8: return static_cast<int8_t>(b[0]);
      case Uint8: return b[0];
      case Int16: { int16_t v; std::memcpy(&v, b, 2); return v; }
      case Uint16: { uint16_t v; std::memcpy(&v, b, 2); return v; }
      case Int32: { int32_t v; std::memcpy(&v, b, 4); return v; }
      case Uint32: { uint32_t v; std::memcpy(&v, b, 4); return v; }
      case Float32: { float v; std::memcpy(&v, b, 4); return v; }
      case Float64: { double v; std::memcpy(&v, b, 8); return v; }
    }
    return 0;
  };

  io::PolygonMesh mesh;
  const Element* vertex_element = nullptr;
  for (const Element& e : elements) {
    const bool is_vertex = e.name == "vertex", is_face = e.name == "face";
    int xyz[3] = {-1, -1, -1}, indices = -1;
    for (size_t k = 0; k < e.properties.size(); ++k) {
      const Property& prop = e.properties[k];
      for (int c = 0; c < 3; ++c)
        if (is_vertex && !prop.list && prop.name == std::string(1, "xyz"[c])) xyz[c] = static_cast<int>(k);
      if (is_face && prop.list && (prop.name == "vertex_indices" || prop.name == "vertex_index"))
        indices = static_cast<int>(k);
    }
    if (is_vertex) {
      if (xyz[0] < 0 || xyz[1] < 0 || xyz[2] < 0)
        throw error(path, "PLY header: element 'vertex' without the properties x, y and z");
      vertex_element = &e;
      // At most what the bytes can hold (a binary record of fixed size, or "0 0 0\n" in ascii).
      mesh.vertices.reserve(io::reserve_for(e.count, ascii ? 6 : 12, bytes.size() - body));
    }
    if (is_face) mesh.faces.reserve(io::reserve_for(e.count, ascii ? 8 : 13, bytes.size() - body));
    for (uint64_t r = 0; r < e.count; ++r) {
      Vec3 p = Vec3::Zero();
      std::vector<int>* face = nullptr;
      for (size_t k = 0; k < e.properties.size(); ++k) {
        const Property& prop = e.properties[k];
        if (!prop.list) {
          const double v = next_value(prop.type, e, r);
          for (int c = 0; c < 3; ++c)
            if (is_vertex && xyz[c] == static_cast<int>(k)) p[c] = v;
          continue;
        }
        const double n = next_value(prop.count_type, e, r);
        if (!(n >= 0 && n <= 1e6 && n == std::floor(n)))
          throw error(path, "PLY: element '" + e.name + "' record " + std::to_string(r) + ": a list of " +
                                io::exact_decimal(n) + " items, expected a count from 0 to 1000000");
        const bool keep = static_cast<int>(k) == indices;
        if (keep) face = &mesh.faces.emplace_back();
        if (!ascii && bytes.size() - at < static_cast<size_t>(n) * kSize[prop.type]) throw truncated(e, r);
        for (int item = 0; item < static_cast<int>(n); ++item) {
          const double v = next_value(prop.type, e, r);
          if (!keep) continue;
          if (!(v >= 0 && v < static_cast<double>(mesh.vertices.size()) && v == std::floor(v)))
            throw error(path, "PLY: face " + std::to_string(r) + " has vertex index " + io::exact_decimal(v) +
                                  ", expected 0 to " + std::to_string(static_cast<long long>(mesh.vertices.size()) - 1) +
                                  (vertex_element ? "" : " (no vertex element before the faces)"));
          face->push_back(static_cast<int>(v));
        }
      }
      if (is_vertex) mesh.vertices.push_back(p);
    }
  }
  if (!vertex_element) throw error(path, "PLY header: no 'vertex' element, expected a mesh or a point cloud");
  if (ascii) {
    while (at < bytes.size() && std::isspace(static_cast<unsigned char>(bytes[at]))) ++at;
    if (at < bytes.size()) warnings.push_back("data after the last PLY record ignored");
  }
  return mesh;
}

// Binary STL read directly, welding as it goes: assimp's STL importer takes over a second per million
// triangles and keeps three vertices per triangle, which the 1M-triangle budget cannot afford. Vertices
// are welded by their exact float bits (-0 as +0) in an open-addressing table over the vertex array.
TriangleMesh read_binary_stl_welded(const std::string& bytes, int& bad) {
  uint32_t n;
  std::memcpy(&n, bytes.data() + 80, 4);
  TriangleMesh mesh;
  mesh.triangles.reserve(n);
  std::vector<std::array<uint32_t, 3>> keys;
  keys.reserve(n / 2 + 16);
  size_t capacity = 1024;
  while (capacity < 6ull * n) capacity <<= 1;  // at most 3n distinct vertices: the table stays at most half full
  std::vector<int32_t> table(capacity, -1);
  const size_t mask = capacity - 1;
  auto vertex = [&](const std::array<uint32_t, 3>& k) {
    uint64_t h = (k[0] * 0x9E3779B97F4A7C15ull) ^ (k[1] * 0xBF58476D1CE4E5B9ull) ^ (k[2] * 0x94D049BB133111EBull);
    h ^= h >> 29;
    for (size_t slot = h & mask;; slot = (slot + 1) & mask) {
      const int32_t id = table[slot];
      if (id < 0) {
        table[slot] = static_cast<int32_t>(keys.size());
        keys.push_back(k);
        return static_cast<int>(keys.size() - 1);
      }
      if (keys[id] == k) return static_cast<int>(id);
    }
  };
  const char* p = bytes.data() + 84;
  for (uint32_t t = 0; t < n; ++t, p += 50) {
    float f[9];
    std::memcpy(f, p + 12, 36);
    bool finite = true;
    for (float x : f) finite = finite && std::isfinite(x);
    if (!finite) {
      ++bad;
      continue;
    }
    Triangle tri;
    for (int c = 0; c < 3; ++c) {
      std::array<uint32_t, 3> k;
      for (int a = 0; a < 3; ++a) {
        float x = f[3 * c + a];
        if (x == 0.0f) x = 0.0f;
        std::memcpy(&k[a], &x, 4);
      }
      tri[c] = vertex(k);
    }
    mesh.triangles.push_back(tri);
  }
  mesh.vertices.resize(keys.size());
  for (size_t i = 0; i < keys.size(); ++i) {
    float x[3];
    std::memcpy(x, keys[i].data(), 12);
    mesh.vertices[i] = Vec3(x[0], x[1], x[2]);
  }
  return mesh;
}

TriangleMesh read_xyz(const std::string& path, const std::string& bytes, std::vector<std::string>& warnings) {
  TriangleMesh mesh;
  size_t pos = 0;
  int line = 0, skipped = 0;
  while (pos < bytes.size()) {
    size_t eol = bytes.find_first_of("\r\n", pos);
    if (eol == std::string::npos) eol = bytes.size();
    std::string_view text(bytes.data() + pos, eol - pos);
    pos = eol + 1;
    ++line;
    std::vector<std::string_view> tok;
    size_t i = 0;
    while (i < text.size()) {
      while (i < text.size() && (text[i] == ' ' || text[i] == '\t' || text[i] == ',' || text[i] == ';')) ++i;
      size_t j = i;
      while (j < text.size() && !(text[j] == ' ' || text[j] == '\t' || text[j] == ',' || text[j] == ';')) ++j;
      if (j > i) tok.emplace_back(text.substr(i, j - i));
      i = j;
    }
    if (tok.empty() || tok[0][0] == '#' || tok[0][0] == '/') continue;
    if (tok.size() < 3) throw error(path + ":" + std::to_string(line), "expected at least 3 numbers x y z, got " + std::to_string(tok.size()));
    Vec3 p, n;
    for (int k = 0; k < 3; ++k) {
      const auto v = io::parse_double(tok[k]);
      if (!v) {
        if (mesh.vertices.empty() && line == 1) goto next_line;  // a column-name header line
        throw error(path + ":" + std::to_string(line), "expected a number, got '" + std::string(tok[k]) + "'");
      }
      p(k) = *v;
    }
    if (!p.allFinite()) {
      ++skipped;
      continue;
    }
    mesh.vertices.push_back(p);
    if (tok.size() >= 6) {
      bool ok = true;
      for (int k = 0; k < 3; ++k) {
        const auto v = io::parse_double(tok[3 + k]);
        ok = ok && v.has_value();
        if (v) n(k) = *v;
      }
      if (ok) mesh.normals.push_back(n);
    }
  next_line:;
  }
  if (mesh.normals.size() != mesh.vertices.size()) mesh.normals.clear();
  if (skipped) warnings.push_back(std::to_string(skipped) + " points with NaN or infinite coordinates skipped");
  if (mesh.vertices.empty()) throw error(path, "no points: expected lines 'x y z [nx ny nz]'");
  return mesh;
}

// The polygons fan-triangulated into result.mesh. Triangles with a non-finite corner (scanners write
// NaN for lost points) or an index out of range are dropped and counted in a warning; a mesh without
// triangles is read as the point cloud of its finite vertices.
// Coordinates are rounded to float and kept in the file's order, as assimp read these formats: scan
// noise is far above float's 7 digits, and the conversion sees the vertices it saw before (the kernel's
// hull of ../shared/scans/ibois-stones/low_res_E22.ply fails its planarity check on the same points in
// double precision or in another order: reported as a kernel issue).
void polygons_to_scan(const std::string& path, io::PolygonMesh polygons, ReadResult& result) {
  TriangleMesh& mesh = result.mesh;
  mesh.vertices = std::move(polygons.vertices);
  // Through a volatile float: GCC 12.2's SLP vectoriser at -O2 drops the double -> float -> double round
  // trip of all but the last component (v.cast<float>().cast<double>() and a plain loop alike).
  for (Vec3& v : mesh.vertices)
    for (int c = 0; c < 3; ++c) {
      volatile float rounded = static_cast<float>(v[c]);
      v[c] = rounded;
    }
  const int n = static_cast<int>(mesh.vertices.size());
  int bad = 0;
  for (const auto& face : polygons.faces)
    for (size_t k = 1; k + 1 < face.size(); ++k) {
      const Triangle t{face[0], face[k], face[k + 1]};
      bool ok = true;
      for (int i : t) ok = ok && i >= 0 && i < n && mesh.vertices[i].allFinite();
      if (ok) mesh.triangles.push_back(t);
      else ++bad;
    }
  if (bad)
    result.warnings.push_back(std::to_string(bad) + " triangles with NaN/infinite coordinates or bad indices dropped");
  if (mesh.triangles.empty()) {
    std::erase_if(mesh.vertices, [](const Vec3& v) { return !v.allFinite(); });
    if (mesh.vertices.empty()) throw error(path, "no triangles and no points: expected a mesh or a point cloud");
    result.warnings.push_back("no faces: treated as a point cloud of " + std::to_string(mesh.vertices.size()) + " points");
  }
}

// Coordinates beyond io::kMaxCoordinate (in the file's units) are a corrupt or mis-scaled file: its
// volumes and fits would overflow. Only the vertices the result uses are checked.
void check_coordinates(const std::string& path, const TriangleMesh& mesh) {
  auto check = [&](const Vec3& v, const std::string& what) {
    if (!v.allFinite()) return;  // dropped or reported elsewhere
    if (const std::string problem = io::coordinate_problem(v.x(), v.y(), v.z()); !problem.empty())
      throw error(path, what + ": " + problem);
  };
  if (mesh.triangles.empty()) {
    for (size_t i = 0; i < mesh.vertices.size(); ++i) check(mesh.vertices[i], "point " + std::to_string(i));
    return;
  }
  for (size_t t = 0; t < mesh.triangles.size(); ++t)
    for (int i : mesh.triangles[t]) check(mesh.vertices[i], "triangle " + std::to_string(t));
}

}  // namespace

bool is_point_cloud_extension(const std::string& path) {
  const std::string ext = lower_extension(path);
  return ext == "pcd" || ext == "xyz" || ext == "pts" || ext == "asc" || ext == "txt";
}

namespace {

ReadResult read_any(const std::string& path) {
  ReadResult result;
  const std::string ext = lower_extension(path);
  result.format = ext;
  // Our own readers for the formats of scans (assimp crashed or aborted on hostile STL and PLY files, and
  // took 16 MB per OBJ); assimp only for the other formats it knows.
  if (ext == "pcd") {
    result.mesh = read_pcd(path, result.warnings);
    return result;
  }
  if (ext == "off") {
    // The OFF reader of `info`: the same files are refused (indices out of range, lying counts).
    polygons_to_scan(path, io::read_off_mesh(path, io::NonFinite::Accept), result);
    return result;
  }
  if (ext == "obj") {
    polygons_to_scan(path, io::read_obj_mesh(path, io::NonFinite::Accept), result);
    return result;
  }
  std::string bytes = io::read_input_file(path);
  if (bytes.empty()) throw error(path, "empty file, expected a mesh or a point cloud");
  if (ext == "xyz" || ext == "pts" || ext == "asc" || ext == "txt") {
    result.mesh = read_xyz(path, bytes, result.warnings);
    return result;
  }
  if (ext == "stl" && looks_like_ascii_stl(bytes)) {
    io::PolygonMesh polygons;
    for (const io::StlTriangle& t : io::parse_ascii_stl(path, std::move(bytes), io::NonFinite::Accept)) {
      const int base = static_cast<int>(polygons.vertices.size());
      polygons.vertices.insert(polygons.vertices.end(), t.begin(), t.end());
      polygons.faces.push_back({base, base + 1, base + 2});
    }
    if (polygons.faces.empty()) throw error(path, "no triangles: expected a mesh");
    polygons_to_scan(path, std::move(polygons), result);
    return result;
  }
  if (ext == "stl") {
    check_binary_stl(path, bytes, result.warnings);
    int bad = 0;
    result.mesh = read_binary_stl_welded(bytes, bad);
    result.welded = true;
    if (bad) result.warnings.push_back(std::to_string(bad) + " triangles with NaN/infinite coordinates or bad indices dropped");
    if (result.mesh.triangles.empty()) throw error(path, "no triangles with finite coordinates: expected a mesh");
    return result;
  }
  if (ext == "ply") {
    normalise_ply_header(path, bytes, result.warnings);
    polygons_to_scan(path, read_ply(path, bytes, result.warnings), result);
    return result;
  }

  Assimp::Importer importer;
  // No post-processing beyond triangulation: welding and repair are done here, deterministically.
  const aiScene* scene = importer.ReadFileFromMemory(bytes.data(), bytes.size(), aiProcess_Triangulate, ext.c_str());
  if (!scene) {
    const std::string why = importer.GetErrorString();
    if (why.find("No suitable reader") != std::string::npos)
      throw error(path, "unsupported file type '" + ext + "': expected a mesh (.stl .obj .ply .off, or another format assimp reads) or a point cloud (.pcd .xyz)");
    throw error(path, std::string("cannot read as ") + (ext.empty() ? "a mesh" : ext) + ": " + why);
  }
  io::PolygonMesh polygons;
  for (unsigned m = 0; m < scene->mNumMeshes; ++m) {
    const aiMesh* am = scene->mMeshes[m];
    const int base = static_cast<int>(polygons.vertices.size());
    for (unsigned v = 0; v < am->mNumVertices; ++v)
      polygons.vertices.emplace_back(am->mVertices[v].x, am->mVertices[v].y, am->mVertices[v].z);
    for (unsigned f = 0; f < am->mNumFaces; ++f) {
      const aiFace& face = am->mFaces[f];
      auto& out = polygons.faces.emplace_back();
      // An index outside this mesh's vertices becomes -1: dropped and counted by polygons_to_scan.
      for (unsigned k = 0; k < face.mNumIndices; ++k)
        out.push_back(face.mIndices[k] < am->mNumVertices ? base + static_cast<int>(face.mIndices[k]) : -1);
    }
  }
  polygons_to_scan(path, std::move(polygons), result);
  return result;
}

}  // namespace

ReadResult read_scan_file(const std::string& path) {
  ReadResult result = read_any(path);
  check_coordinates(path, result.mesh);
  return result;
}

}  // namespace ballast::scan
