#include "ballast/shape/io/shape_set.h"

#include <chrono>
#include <cmath>
#include <ctime>

#include "ballast/shape/io/atomic_file.h"
#include "ballast/shape/io/input_file.h"
#include "ballast/shape/io/json_file.h"

namespace ballast::io {

using nlohmann::json;

namespace {

bool known_units(const std::string& units) { return units == "m" || units == "mm"; }

[[noreturn]] void fail(const std::string& where, const std::string& what) { throw IoError(where + ": " + what); }

const json& member(const json& object, const char* key, const std::string& where) {
  auto it = object.find(key);
  if (it == object.end()) fail(where, std::string("missing \"") + key + "\"");
  return *it;
}

std::vector<Vec3> parse_vertices(const json& array, bool millimetres, const std::string& where) {
  if (!array.is_array()) fail(where, "\"vertices\" must be an array of [x, y, z]");
  std::vector<Vec3> vertices;
  vertices.reserve(array.size());
  for (size_t v = 0; v < array.size(); ++v) {
    const json& p = array[v];
    if (!p.is_array() || p.size() != 3 || !p[0].is_number() || !p[1].is_number() || !p[2].is_number())
      fail(where, "vertex " + std::to_string(v) + " is " + p.dump() + ", expected [x, y, z] with 3 numbers");
    Vec3 x(p[0].get<double>(), p[1].get<double>(), p[2].get<double>());
    if (const std::string problem = coordinate_problem(x.x(), x.y(), x.z()); !problem.empty())
      fail(where, "vertex " + std::to_string(v) + ": " + problem);
    // Division, not multiplication by 1e-3: x/1000 is the double nearest to the true value in metres.
    vertices.push_back(millimetres ? Vec3(x / 1000.0) : x);
  }
  return vertices;
}

std::vector<std::vector<int>> parse_faces(const json& array, size_t num_vertices, const std::string& where) {
  if (!array.is_array()) fail(where, "\"faces\" must be an array of arrays of vertex indices");
  std::vector<std::vector<int>> faces;
  faces.reserve(array.size());
  for (size_t f = 0; f < array.size(); ++f) {
    const json& loop = array[f];
    if (!loop.is_array() || loop.size() < 3) fail(where, "face " + std::to_string(f) + " must be an array of at least 3 vertex indices");
    std::vector<int>& face = faces.emplace_back();
    for (const json& i : loop) {
      if (!i.is_number_integer() || i.get<long long>() < 0 || i.get<long long>() >= static_cast<long long>(num_vertices))
        fail(where, "face " + std::to_string(f) + " has vertex index " + i.dump() + ", expected an integer from 0 to " +
                        std::to_string(num_vertices - 1));
      face.push_back(i.get<int>());
    }
  }
  return faces;
}

ShapeEntry parse_shape(const json& entry, size_t index, bool millimetres, const std::string& path) {
  std::string where = path + ": shape " + std::to_string(index);
  if (!entry.is_object()) fail(where, "expected an object with name, vertices, faces");
  const json& name = member(entry, "name", where);
  if (!name.is_string()) fail(where, "\"name\" must be a string");
  ShapeEntry shape{name.get<std::string>(), {}, json::object()};
  where += " ('" + shape.name + "')";
  if (auto a = entry.find("attributes"); a != entry.end()) {
    if (!a->is_object()) fail(where, "\"attributes\" must be an object");
    shape.attributes = *a;
  }
  std::vector<Vec3> vertices = parse_vertices(member(entry, "vertices", where), millimetres, where);
  auto faces = parse_faces(member(entry, "faces", where), vertices.size(), where);
  shape.shape = with_file_context(where, [&] { return ConvexPolyhedron::from_mesh(std::move(vertices), faces); });
  return shape;
}

// nlohmann's pretty printing puts every number of every vertex on its own line; this layout keeps one
// vertex or face per line and lets nlohmann format each value (escaping, round-trip doubles).
std::string nested(const json& value, int indent) {
  std::string text = value.dump(2);
  std::string out;
  for (char c : text) {
    out += c;
    if (c == '\n') out.append(indent, ' ');
  }
  return out;
}

void write_shape(std::ostream& out, const ShapeEntry& entry, bool millimetres) {
  out << "    {\n      \"name\": " << json(entry.name).dump() << ",\n";
  out << "      \"attributes\": " << nested(entry.attributes, 6) << ",\n";
  out << "      \"vertices\": [\n";
  const auto& vertices = entry.shape.vertices();
  for (size_t v = 0; v < vertices.size(); ++v) {
    const Vec3 x = millimetres ? Vec3(vertices[v] * 1000.0) : vertices[v];
    out << "        " << json::array({x.x(), x.y(), x.z()}).dump() << (v + 1 < vertices.size() ? ",\n" : "\n");
  }
  out << "      ],\n      \"faces\": [\n";
  for (int f = 0; f < entry.shape.num_faces(); ++f) {
    auto face = entry.shape.face(f);
    out << "        " << json(std::vector<int>(face.begin(), face.end())).dump()
        << (f + 1 < entry.shape.num_faces() ? ",\n" : "\n");
  }
  out << "      ]\n    }";
}

}  // namespace

json make_provenance() {
  const std::time_t now = std::chrono::system_clock::to_time_t(std::chrono::system_clock::now());
  std::tm utc{};
  gmtime_r(&now, &utc);
  char stamp[32];
  std::strftime(stamp, sizeof stamp, "%Y-%m-%dT%H:%M:%SZ", &utc);
  return {{"tool", "ballast"}, {"tool_version", BALLAST_VERSION}, {"created_utc", stamp}};
}

ShapeSet read_shape_set(const std::string& path) {
  const json doc = read_json_file(path);
  if (!doc.is_object()) fail(path, "expected a JSON object with \"format\": \"" + std::string(kShapeSetFormat) + "\"");
  const json& format = member(doc, "format", path);
  if (format != kShapeSetFormat)
    fail(path, "\"format\" is " + format.dump() + ", expected \"" + kShapeSetFormat + "\" (not a ballast shape set)");
  const json& version = member(doc, "version", path);
  if (!version.is_number_integer() || version.get<long long>() < 1)
    fail(path, "\"version\" is " + version.dump() + ", expected a positive integer");
  if (version.get<long long>() > kShapeSetVersion)
    fail(path, "format version " + version.dump() + " is newer than this build of ballast (" BALLAST_VERSION
               ") reads (up to version " + std::to_string(kShapeSetVersion) + "); use a newer ballast");
  const json& units = member(doc, "units", path);
  if (!units.is_string() || !known_units(units.get<std::string>()))
    fail(path, "\"units\" is " + units.dump() + ", expected \"m\" or \"mm\"");
  const bool millimetres = units == "mm";

  ShapeSet set;
  if (auto p = doc.find("provenance"); p != doc.end()) {
    if (!p->is_object()) fail(path, "\"provenance\" must be an object");
    set.provenance = *p;
  }
  const json& shapes = member(doc, "shapes", path);
  if (!shapes.is_array()) fail(path, "\"shapes\" must be an array");
  set.shapes.reserve(shapes.size());
  for (size_t i = 0; i < shapes.size(); ++i) set.shapes.push_back(parse_shape(shapes[i], i, millimetres, path));
  return set;
}

void write_shape_set(const ShapeSet& set, const std::string& path, const std::string& units) {
  if (!known_units(units)) throw IoError("cannot write " + path + ": units '" + units + "', expected m or mm");
  if (!set.provenance.is_object()) throw IoError("cannot write " + path + ": the provenance must be a JSON object");
  for (size_t i = 0; i < set.shapes.size(); ++i) {
    const ShapeEntry& e = set.shapes[i];
    if (e.shape.empty())
      throw IoError("cannot write " + path + ": shape " + std::to_string(i) + " ('" + e.name + "') is empty");
    if (!e.attributes.is_object())
      throw IoError("cannot write " + path + ": shape " + std::to_string(i) + " ('" + e.name + "'): attributes must be an object");
  }
  json provenance = set.provenance;
  const json defaults = make_provenance();  // a named object: items() of a temporary would dangle
  for (const auto& [key, value] : defaults.items())
    if (!provenance.contains(key)) provenance[key] = value;

  write_file_atomically(path, [&](std::ostream& out) {
    out << "{\n  \"format\": \"" << kShapeSetFormat << "\",\n  \"version\": " << kShapeSetVersion
        << ",\n  \"units\": " << json(units).dump() << ",\n  \"provenance\": " << nested(provenance, 2)
        << ",\n  \"shapes\": [";
    for (size_t i = 0; i < set.shapes.size(); ++i) {
      out << (i == 0 ? "\n" : ",\n");
      write_shape(out, set.shapes[i], units == "mm");
    }
    out << (set.shapes.empty() ? "]\n}\n" : "\n  ]\n}\n");
  });
}

}  // namespace ballast::io
