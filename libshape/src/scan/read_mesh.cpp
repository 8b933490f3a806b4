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
#include "ballast/shape/io/off.h"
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

// assimp 5.2 reads past the end of a truncated binary PLY (it crashes), so the body is checked against
// the header first: every element's records are walked (list properties by their counts) and must fit
// in the file; an ascii body must have a line per record.
void check_ply_body(const std::string& path, const std::string& bytes) {
  const size_t end = bytes.find("end_header\n");
  const size_t body = end + 11;
  std::istringstream header(bytes.substr(0, end));
  std::string line, format;
  struct Property {
    int size = 0, count_size = 0;  // count_size > 0 for a list
  };
  struct Element {
    std::string name;
    long long count = 0;
    std::vector<Property> properties;
  };
  std::vector<Element> elements;
  auto type_size = [&](const std::string& t) {
    if (t == "char" || t == "uchar" || t == "int8" || t == "uint8") return 1;
    if (t == "short" || t == "ushort" || t == "int16" || t == "uint16") return 2;
    if (t == "int" || t == "uint" || t == "float" || t == "int32" || t == "uint32" || t == "float32") return 4;
    if (t == "double" || t == "float64") return 8;
    throw error(path, "PLY header: unknown property type '" + t + "'");
  };
  while (std::getline(header, line)) {
    std::istringstream words(line);
    std::string key;
    words >> key;
    if (key == "format") words >> format;
    else if (key == "element") {
      Element e;
      words >> e.name >> e.count;
      if (!words || e.count < 0) throw error(path, "PLY header: bad element line '" + line.substr(0, 80) + "'");
      // Capped here, so that the sums and products below cannot overflow.
      io::check_claimed_count(path, static_cast<uint64_t>(e.count), "'" + e.name + "' elements", 1,
                              bytes.size() - body + 1);
      elements.push_back(e);
    } else if (key == "property") {
      if (elements.empty()) throw error(path, "PLY header: property before any element");
      std::string type;
      words >> type;
      Property prop;
      if (type == "list") {
        std::string count_type, item_type;
        words >> count_type >> item_type;
        if (count_type.find("float") != std::string::npos || count_type == "double")
          throw error(path, "PLY header: a list's count type is '" + count_type + "', expected an integer type");
        prop.count_size = type_size(count_type);
        prop.size = type_size(item_type);
      } else {
        prop.size = type_size(type);
      }
      elements.back().properties.push_back(prop);
    }
  }
  if (elements.size() > 1000) throw error(path, "PLY header: " + std::to_string(elements.size()) + " elements, expected at most 1000");
  for (const auto& e : elements)
    if (e.properties.size() > 1000)
      throw error(path, "PLY header: element '" + e.name + "' has " + std::to_string(e.properties.size()) +
                            " properties, expected at most 1000");
  if (format == "ascii") {
    long long records = 0;
    for (const auto& e : elements) records += e.count;
    long long lines = 0;
    bool in_line = false;
    for (size_t i = body; i < bytes.size(); ++i) {
      const char c = bytes[i];
      if (c == '\n' || c == '\r') {
        lines += in_line;
        in_line = false;
      } else if (c != ' ' && c != '\t') {
        in_line = true;
      }
    }
    lines += in_line;
    if (lines < records)
      throw error(path, "truncated ascii PLY: the header announces " + std::to_string(records) + " records, the body has " +
                            std::to_string(lines) + " lines");
    return;
  }
  if (format != "binary_little_endian" && format != "binary_big_endian")
    throw error(path, "PLY header: unknown format '" + format + "', expected ascii, binary_little_endian or binary_big_endian");
  const bool big = format == "binary_big_endian";
  auto read_count = [&](size_t at, int size) -> unsigned long long {
    unsigned long long v = 0;
    for (int k = 0; k < size; ++k) {
      const unsigned char byte = static_cast<unsigned char>(bytes[at + (big ? k : size - 1 - k)]);
      v = (v << 8) | byte;
    }
    return v;
  };
  size_t at = body;
  for (const auto& e : elements) {
    bool fixed = true;
    size_t record = 0;
    for (const auto& prop : e.properties) {
      fixed = fixed && prop.count_size == 0;
      record += prop.size;
    }
    if (fixed) {
      if (static_cast<unsigned long long>(e.count) * record > bytes.size() - at)
        throw error(path, "truncated binary PLY: element '" + e.name + "' needs " + std::to_string(e.count * record) +
                              " bytes, " + std::to_string(bytes.size() - at) + " remain");
      at += e.count * record;
      continue;
    }
    for (long long r = 0; r < e.count; ++r)
      for (const auto& prop : e.properties) {
        if (prop.count_size == 0) {
          at += prop.size;
        } else {
          // A count of at most 4 bytes times an item of at most 8: no overflow.
          if (at + prop.count_size > bytes.size()) at = bytes.size() + 1;
          else at += prop.count_size + std::min<unsigned long long>(read_count(at, prop.count_size), 1ull << 32) * prop.size;
        }
        if (at > bytes.size())
          throw error(path, "truncated binary PLY: element '" + e.name + "' record " + std::to_string(r) + " of " +
                                std::to_string(e.count) + " runs past the end of the file");
      }
  }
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

// Polygons fan-triangulated. Non-finite vertices are refused by the reader, like every coordinate beyond
// the range of io::kMaxCoordinate.
TriangleMesh read_off_scan(const std::string& path) {
  io::PolygonMesh off = io::read_off_mesh(path);
  TriangleMesh mesh;
  mesh.vertices = std::move(off.vertices);
  for (const auto& face : off.faces)
    for (size_t k = 1; k + 1 < face.size(); ++k) mesh.triangles.push_back({face[0], face[k], face[k + 1]});
  if (mesh.triangles.empty() && mesh.vertices.empty()) throw error(path, "no vertices and no faces: expected a mesh");
  return mesh;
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
  if (ext == "pcd") {
    result.mesh = read_pcd(path, result.warnings);
    return result;
  }
  if (ext == "off") {
    // Our OFF reader, not assimp's: it refuses out-of-range indices and lying counts, as `info` does.
    result.mesh = read_off_scan(path);
    return result;
  }
  std::string bytes = io::read_input_file(path);
  if (bytes.empty()) throw error(path, "empty file, expected a mesh or a point cloud");
  if (ext == "xyz" || ext == "pts" || ext == "asc" || ext == "txt") {
    result.mesh = read_xyz(path, bytes, result.warnings);
    return result;
  }
  if (ext == "stl" && !looks_like_ascii_stl(bytes)) {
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
    check_ply_body(path, bytes);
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
  int bad = 0;
  TriangleMesh& mesh = result.mesh;
  std::vector<Vec3> points;  // vertices of meshes without faces
  for (unsigned m = 0; m < scene->mNumMeshes; ++m) {
    const aiMesh* am = scene->mMeshes[m];
    const int base = static_cast<int>(mesh.vertices.size());
    for (unsigned v = 0; v < am->mNumVertices; ++v)
      mesh.vertices.emplace_back(am->mVertices[v].x, am->mVertices[v].y, am->mVertices[v].z);
    int triangles_here = 0;
    for (unsigned f = 0; f < am->mNumFaces; ++f) {
      const aiFace& face = am->mFaces[f];
      if (face.mNumIndices < 3) continue;
      for (unsigned k = 1; k + 1 < face.mNumIndices; ++k) {
        Triangle t{base + static_cast<int>(face.mIndices[0]), base + static_cast<int>(face.mIndices[k]),
                   base + static_cast<int>(face.mIndices[k + 1])};
        bool ok = true;
        for (int i : t) ok = ok && i >= base && i < static_cast<int>(mesh.vertices.size()) && mesh.vertices[i].allFinite();
        if (!ok) {
          ++bad;
          continue;
        }
        mesh.triangles.push_back(t);
        ++triangles_here;
      }
    }
    if (triangles_here == 0)
      for (unsigned v = 0; v < am->mNumVertices; ++v) points.push_back(mesh.vertices[base + v]);
  }
  if (bad) result.warnings.push_back(std::to_string(bad) + " triangles with NaN/infinite coordinates or bad indices dropped");
  if (mesh.triangles.empty()) {
    // A point cloud (PLY without faces) or an empty mesh.
    mesh.vertices.clear();
    for (const Vec3& p : points)
      if (p.allFinite()) mesh.vertices.push_back(p);
    if (mesh.vertices.empty()) throw error(path, "no triangles and no points: expected a mesh or a point cloud");
    result.warnings.push_back("no faces: treated as a point cloud of " + std::to_string(mesh.vertices.size()) + " points");
  }
  return result;
}

}  // namespace

ReadResult read_scan_file(const std::string& path) {
  ReadResult result = read_any(path);
  check_coordinates(path, result.mesh);
  return result;
}

}  // namespace ballast::scan
