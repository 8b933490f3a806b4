// read_shapes_any / write_shapes_any: one entry point for every shape format, chosen by extension.
#include <algorithm>
#include <cctype>
#include <filesystem>

#include "ballast/shape/io/obj.h"
#include "ballast/shape/io/off.h"
#include "ballast/shape/io/shape_set.h"
#include "ballast/shape/io/stl.h"
#include "ballast/shape/io/yade_text.h"

namespace ballast::io {

namespace {

enum class Format { Native, Off, Obj, Stl, Yade };

constexpr const char* kSupported = ".shapes.json, .off, .obj, .stl, .txt (Yade textPolyhedra)";

Format format_of(const std::string& path) {
  std::string name = std::filesystem::path(path).filename().string();
  std::transform(name.begin(), name.end(), name.begin(), [](unsigned char c) { return std::tolower(c); });
  auto ends_with = [&](std::string_view suffix) { return name.ends_with(suffix); };
  if (ends_with(".shapes.json")) return Format::Native;
  if (ends_with(".off")) return Format::Off;
  if (ends_with(".obj")) return Format::Obj;
  if (ends_with(".stl")) return Format::Stl;
  if (ends_with(".txt")) return Format::Yade;
  const std::string extension = std::filesystem::path(name).extension().string();
  throw IoError(path + ": unknown extension '" + extension + "', expected one of " + kSupported);
}

const char* format_name(Format f) {
  switch (f) {
    case Format::Native: return "ballast-shapes";
    case Format::Off: return "off";
    case Format::Obj: return "obj";
    case Format::Stl: return "stl";
    case Format::Yade: return "yade-text";
  }
  return "";
}

const ConvexPolyhedron& the_only_shape(const ShapeSet& set, const std::string& path) {
  if (set.shapes.size() != 1)
    throw IoError("cannot write " + path + ": this format holds one polyhedron and the set has " +
                  std::to_string(set.shapes.size()) + "; use .shapes.json or .txt for several");
  return set.shapes.front().shape;
}

}  // namespace

ShapeSet read_shapes_any(const std::string& path) {
  const Format format = format_of(path);
  if (format == Format::Native) return read_shape_set(path);
  ShapeSet set;
  set.provenance = {{"source", path}, {"source_format", format_name(format)}};
  if (format == Format::Yade) {
    for (YadeBody& body : read_yade_text(path))
      set.shapes.push_back({"yade_" + std::to_string(body.id), std::move(body.shape),
                            {{"source_file", path}, {"yade_id", body.id}}});
    return set;
  }
  ConvexPolyhedron shape = format == Format::Off ? read_off(path) : format == Format::Obj ? read_obj(path) : read_stl(path);
  set.shapes.push_back({std::filesystem::path(path).stem().string(), std::move(shape), {{"source_file", path}}});
  return set;
}

void write_shapes_any(const ShapeSet& set, const std::string& path) {
  switch (format_of(path)) {
    case Format::Native: return write_shape_set(set, path);
    case Format::Off: return write_off(the_only_shape(set, path), path);
    case Format::Obj: return write_obj(the_only_shape(set, path), path);
    case Format::Stl: return write_stl(the_only_shape(set, path), path);
    case Format::Yade: {
      std::vector<YadeBody> bodies;
      for (size_t i = 0; i < set.shapes.size(); ++i) {
        const auto id = set.shapes[i].attributes.find("yade_id");
        const bool has_id = id != set.shapes[i].attributes.end() && id->is_number_integer();
        bodies.push_back({has_id ? id->get<int>() : static_cast<int>(i), set.shapes[i].shape});
      }
      return write_yade_text(bodies, path);
    }
  }
}

}  // namespace ballast::io
