// `ballast stats`: the shape descriptors of every rock of one or more sets (shapes.csv) and their
// summary per set (summary.json). Definitions: docs/stats.md; the library does the work
// (libshape/src/shape_stats/descriptors.cpp, compare.cpp).
#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <set>
#include <sstream>

#include "../commands.h"
#include "ballast/shape/io/atomic_file.h"
#include "ballast/shape/io/number_text.h"
#include "ballast/shape/io/output_set.h"
#include "ballast/shape/shape_stats/compare.h"
#include "stats_input.h"

namespace ballast::cli {
namespace {

std::string csv_field(const std::string& s) {
  if (s.find_first_of(",\"\n\r") == std::string::npos) return s;
  std::string out = "\"";
  for (char c : s) out += c == '"' ? std::string("\"\"") : std::string(1, c);
  return out + "\"";
}

SmallFaceFilter read_filter(Args& args) {
  SmallFaceFilter f;
  f.min_face_area_fraction = args.number("min-face-fraction", f.min_face_area_fraction);
  f.min_edge_length_ratio = args.number("min-edge-ratio", f.min_edge_length_ratio);
  if (!(f.min_face_area_fraction >= 0.0 && f.min_face_area_fraction < 1.0))
    throw CliError("--min-face-fraction: expected a fraction of the surface from 0 to below 1, got " +
                   io::exact_decimal(f.min_face_area_fraction));
  if (!(f.min_edge_length_ratio >= 0.0 && f.min_edge_length_ratio < 1.0))
    throw CliError("--min-edge-ratio: expected a fraction of r_eq from 0 to below 1, got " +
                   io::exact_decimal(f.min_edge_length_ratio));
  return f;
}

std::string subdir_name(const std::string& path, bool with_parent) {
  std::string name = std::filesystem::path(path).filename().string();
  const std::string parent = std::filesystem::path(path).parent_path().filename().string();
  if (with_parent && !parent.empty() && parent != "." && parent != "..") name = parent + "_" + name;
  for (const char* ext : {".shapes.json", ".off", ".obj", ".stl", ".txt"}) {
    const std::string e = ext;
    if (name.size() > e.size() && name.compare(name.size() - e.size(), e.size(), e) == 0) {
      name.resize(name.size() - e.size());
      break;
    }
  }
  for (char& c : name)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_' || c == '.')) c = '_';
  return name.empty() ? "set" : name;
}

int run(Args& args) {
  const std::string out_dir = args.value_or("out", "");
  const SmallFaceFilter filter = read_filter(args);
  const std::string units = args.value_or("units", "");
  const bool write_pooled = args.flag("pooled");
  args.finish();
  if (args.positionals().empty())
    throw CliError("expected at least one SET (a .shapes.json, .off, .obj, .stl or .txt file)");
  if (out_dir.empty()) throw CliError("--out DIR is required");

  io::OutputSet outputs(out_dir);  // an existing file as --out: refused before any work
  outputs.protect(args.positionals());
  std::vector<LoadedSet> sets;
  for (size_t i = 0; i < args.positionals().size(); ++i)
    sets.push_back(load_set(args.positionals()[i], "SET " + std::to_string(i + 1), "units", units));

  // One set: DIR/shapes.csv and DIR/summary.json; several: DIR/<name>/..., names from the files.
  // `dirs` are the folders as the user will find them; the files are written into the staging folder.
  std::vector<std::filesystem::path> dirs, staged;
  std::set<std::string> used, stems;
  bool stems_unique = true;
  for (const auto& s : sets) stems_unique = stems.insert(subdir_name(s.path, false)).second && stems_unique;
  for (size_t i = 0; i < sets.size(); ++i) {
    if (sets.size() == 1) {
      dirs.emplace_back(out_dir);
      staged.emplace_back(outputs.stage());
      continue;
    }
    std::string name = subdir_name(sets[i].path, !stems_unique);
    if (used.count(name)) name += "_" + std::to_string(i + 1);
    used.insert(name);
    dirs.push_back(std::filesystem::path(out_dir) / name);
    staged.push_back(std::filesystem::path(outputs.stage()) / name);
  }

  std::vector<std::string> written;  // printed once the outputs are in place
  std::printf("%-28s %7s %8s %8s %8s %8s %10s %9s\n", "set", "rocks", "faces", "vertices", "I/L", "S/I", "sphericity",
              "sieve mm");
  for (size_t i = 0; i < sets.size(); ++i) {
    const LoadedSet& ls = sets[i];
    SetDescriptors d;
    d.filter = filter;
    d.rocks.reserve(ls.set.shapes.size());
    // Where each rock's pooled values start (faces, corners, edges), for pooled.csv.
    std::vector<std::array<size_t, 3>> starts;
    for (const auto& e : ls.set.shapes) {
      starts.push_back(
          {d.pooled.face_area_m2.size(), d.pooled.face_angle_rad.size(), d.pooled.dihedral_angle_rad.size()});
      try {
        d.rocks.push_back(describe_rock(e.shape, filter, &d.pooled));
      } catch (const GeometryError& err) {
        throw CliError("SET " + std::to_string(i + 1) + ": " + ls.path + ": shape '" + e.name + "': " + err.what());
      }
    }
    std::error_code ec;
    std::filesystem::create_directories(staged[i], ec);
    if (ec) throw CliError("--out: cannot create directory '" + staged[i].string() + "': " + ec.message());

    io::write_file_atomically((staged[i] / "shapes.csv").string(), [&](std::ostream& out) {
      out << "name";
      for (const auto& h : rock_csv_header()) out << ',' << h;
      out << '\n';
      for (size_t r = 0; r < d.rocks.size(); ++r) {
        out << csv_field(ls.set.shapes[r].name);
        for (double v : rock_csv_values(d.rocks[r])) out << ',' << io::exact_decimal(v);
        out << '\n';
      }
    });
    if (write_pooled) {
      starts.push_back(
          {d.pooled.face_area_m2.size(), d.pooled.face_angle_rad.size(), d.pooled.dihedral_angle_rad.size()});
      io::write_file_atomically((staged[i] / "pooled.csv").string(), [&](std::ostream& out) {
        out << "name,quantity,value\n";
        for (size_t r = 0; r < d.rocks.size(); ++r) {
          const std::string name = csv_field(ls.set.shapes[r].name);
          for (size_t k = starts[r][0]; k < starts[r + 1][0]; ++k)
            out << name << ",face_area_m2," << io::exact_decimal(d.pooled.face_area_m2[k]) << '\n';
          for (size_t k = starts[r][0]; k < starts[r + 1][0]; ++k)
            out << name << ",face_area_fraction," << io::exact_decimal(d.pooled.face_area_fraction[k]) << '\n';
          for (size_t k = starts[r][1]; k < starts[r + 1][1]; ++k)
            out << name << ",face_angle_deg," << io::exact_decimal(d.pooled.face_angle_rad[k] * (180.0 / M_PI)) << '\n';
          for (size_t k = starts[r][2]; k < starts[r + 1][2]; ++k)
            out << name << ",dihedral_angle_deg," << io::exact_decimal(d.pooled.dihedral_angle_rad[k] * (180.0 / M_PI))
                << '\n';
        }
      });
    }
    nlohmann::json summary = {
        {"format", "ballast-stats-summary"},
        {"version", 1},
        {"tool", "ballast stats"},
        {"tool_version", BALLAST_VERSION},
        {"set", ls.path},
        {"rocks", d.rocks.size()},
        {"units", "SI: lengths m, areas m^2, volumes m^3; angles deg; counts and ratios dimensionless (\"1\")"},
        {"units_in_file", ls.units_line()},
        {"small_face_filter",
         {{"min_face_area_fraction", filter.min_face_area_fraction},
          {"min_edge_length_ratio", filter.min_edge_length_ratio},
          {"text", filter.text()}}},
        {"methods",
         {{"L_I_S", "extents along the principal axes of inertia (L >= I >= S)"},
          {"box_L_I_S",
           "minimal-width box: exact minimal width S, then the projected outline's minimal width and "
           "the extent across it"},
          {"sieve_size", "intermediate extent of the minimal-width box"},
          {"sphericity", "Wadell: pi^(1/3) (6V)^(2/3) / A"},
          {"orientation_tensor",
           "F = (1/A) sum_f A_f n_f n_f^T (Bagi & Orosz), eigenvalues F1 >= F2 >= F3; "
           "sot_elongation = F3/F2, sot_flatness = F2/F1"},
          {"dihedral_angle", "interior: pi - angle between the outward normals of the two faces"},
          {"confidence_interval", "mean +- t_{0.975, n-1} s / sqrt(n)"},
          {"percentiles", "linear interpolation between order statistics (type 7)"},
          {"definitions", "docs/stats.md"}}},
        {"provenance", ls.set.provenance}};
    nlohmann::json stats = nlohmann::json::object();
    for (const Statistic& s : d.statistics()) stats[s.name] = statistic_summary(s);
    summary["statistics"] = stats;
    io::write_file_atomically((staged[i] / "summary.json").string(),
                              [&](std::ostream& out) { out << summary.dump(2) << '\n'; });
    const auto mean = [&](const char* name) { return stats[name]["mean"].get<double>(); };
    std::string label = ls.label.size() > 28 ? "…" + ls.label.substr(ls.label.size() - 26) : ls.label;
    std::printf("%-28s %7zu %8.2f %8.2f %8.3f %8.3f %10.3f %9.2f\n", label.c_str(), d.rocks.size(),
                mean("faces_filtered"), mean("vertices_filtered"), mean("elongation"), mean("flatness"),
                mean("sphericity"), mean("sieve_size_m") * 1e3);
    written.push_back("  wrote " + (dirs[i] / "shapes.csv").string() + " and " + (dirs[i] / "summary.json").string() +
                      (write_pooled ? " and pooled.csv" : ""));
  }
  outputs.commit();
  for (const std::string& line : written) std::printf("%s\n", line.c_str());
  std::printf("means; faces and vertices after the filter: %s\n", filter.text().c_str());
  return 0;
}

}  // namespace

const Command kStats{
    "stats",
    "shape statistics of rock sets: shapes.csv (one row per rock) and summary.json per set",
    "usage: ballast stats SET... --out DIR [--min-face-fraction F] [--min-edge-ratio R] [--units m|mm] [--pooled]\n\n"
    "Per rock: faces, vertices, edges (as built and after the small-face filter); volume, surface, r_eq;\n"
    "L >= I >= S along the principal axes of inertia and the minimal-width box; elongation I/L, flatness S/I,\n"
    "L/S; Wadell sphericity; the surface-orientation tensor's eigenvalues and indices; sieve size. Pooled\n"
    "over the set: face areas (absolute and as surface fractions), face polygon angles, dihedral angles.\n"
    "Definitions: docs/stats.md.\n\n"
    "  SET...                 shape sets: .shapes.json, .off, .obj, .stl, .txt (Yade)\n"
    "  --out DIR              one SET: DIR/shapes.csv and DIR/summary.json; several: DIR/<name>/ each, <name>\n"
    "                         the file's stem (with its folder's name in front when stems repeat)\n"
    "                         (shapes.csv: SI units, names say them; summary.json: n, mean, sd, 95 % confidence\n"
    "                         interval, min, median, percentiles, max per statistic; histograms of pooled values)\n"
    "  --min-face-fraction F  faces smaller than F of the rock's surface are not counted (default 0.01)\n"
    "  --min-edge-ratio R     edges shorter than R r_eq are contracted (default 0.05)\n"
    "  --units m|mm           the length unit of files that declare none (.off, .obj, .stl, .txt); default m\n"
    "  --pooled               also DIR/pooled.csv: every pooled value (name, quantity, value): face areas (m^2),\n"
    "                         area fractions, face polygon angles and dihedral angles (deg)\n"
    "DIR appears complete or not at all: every file is written into a staging folder beside it first.\n",
    run,
    {"pooled"}};

}  // namespace ballast::cli
