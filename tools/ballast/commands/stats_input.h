// Reading the shape sets that `ballast stats` and `ballast compare` describe: any supported format,
// with the length unit the file declares (native sets) or the user states (formats without units),
// and one clear line for a missing, unreadable, invalid or empty set.
#pragma once
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "../cli.h"
#include "ballast/shape/io/shape_set.h"

namespace ballast::cli {

struct LoadedSet {
  std::string path, label;
  io::ShapeSet set;
  std::string declared_units;  // "m" or "mm" from the file (native sets), or from --units-*; empty: none
  bool units_from_option = false;
  std::string units_line() const {
    if (declared_units == "mm")
      return std::string("lengths ") + (units_from_option ? "stated" : "declared") +
             " in mm, converted to metres on reading (x 0.001)";
    if (declared_units == "m") return std::string("lengths ") + (units_from_option ? "stated" : "declared") + " in m";
    return "the format declares no length unit: read as metres";
  }
};

inline bool is_native_set(const std::string& path) {
  const std::string name = std::filesystem::path(path).filename().string();
  return name.size() >= 12 && name.compare(name.size() - 12, 12, ".shapes.json") == 0;
}

// The "units" member of a native set, without building its shapes.
inline std::string native_units(const std::string& path) {
  std::ifstream in(path);
  if (!in) return "";
  const nlohmann::json::parser_callback_t skip_shapes = [](int depth, nlohmann::json::parse_event_t event,
                                                           nlohmann::json& parsed) {
    return !(event == nlohmann::json::parse_event_t::key && depth == 1 && parsed == "shapes");
  };
  try {
    const nlohmann::json doc = nlohmann::json::parse(in, skip_shapes, /*allow_exceptions=*/true);
    const auto u = doc.find("units");
    return u != doc.end() && u->is_string() ? u->get<std::string>() : "";
  } catch (const std::exception&) {
    return "";  // read_shapes_any reports the real problem
  }
}

inline std::string set_label(const std::string& path) {
  const std::filesystem::path p(path);
  std::string name = p.filename().string();
  const std::string parent = p.parent_path().filename().string();
  return parent.empty() || parent == "." ? name : parent + "/" + name;
}

// `what` names the argument in errors ("SET 2", "A"); `units_option` is "", "m" or "mm".
inline LoadedSet load_set(const std::string& path, const std::string& what, const std::string& option_name,
                          const std::string& units_option) {
  LoadedSet s;
  s.path = path;
  s.label = set_label(path);
  if (!units_option.empty() && units_option != "m" && units_option != "mm")
    throw CliError("--" + option_name + ": expected m or mm, got '" + units_option + "'");
  try {
    s.set = io::read_shapes_any(path);
  } catch (const std::exception& e) {
    throw CliError(what + ": " + e.what());
  }
  if (s.set.shapes.empty()) throw CliError(what + ": " + path + " holds no shapes; expected at least one rock");
  if (is_native_set(path)) {
    s.declared_units = native_units(path);
    if (!units_option.empty() && units_option != s.declared_units)
      throw CliError("--" + option_name + " " + units_option + ": " + path + " declares its units as \"" +
                     s.declared_units +
                     "\"; the option states units for formats that have none (.off, .obj, .stl, .txt)");
  } else if (!units_option.empty()) {
    s.declared_units = units_option;
    s.units_from_option = true;
    if (units_option == "mm")
      for (auto& e : s.set.shapes) e.shape = e.shape.scaled(Vec3::Constant(1e-3));
  }
  return s;
}

}  // namespace ballast::cli
