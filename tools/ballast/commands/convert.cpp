// `ballast convert INPUT... --out DIR`: scans (meshes or point clouds) to convex polyhedra, in batch.
// One bad file is reported on stderr (one line, naming it) and skipped; the others still convert and
// the exit code is 1 if any failed (2 for bad usage).
//
// Outputs in DIR: <stem>.off per converted input, shapes.shapes.json (all of them, metres, with
// provenance: tool, options, sources), convert.json ({"tool", "options", "records": [...]}, one record
// per input: see the usage text), and index.html when --html is given.
#include <glob.h>

#include <algorithm>
#include <filesystem>
#include <iostream>
#include <set>

#include "../commands.h"
#include "ballast/shape/io/atomic_file.h"
#include "ballast/shape/io/off.h"
#include "ballast/shape/io/output_set.h"
#include "ballast/shape/io/shape_set.h"
#include "ballast/shape/scan/convert_scan.h"
#include "ballast/shape/scan/scan_html.h"

namespace ballast::cli {
namespace {

namespace fs = std::filesystem;

bool is_scan_extension(const fs::path& p) {
  std::string ext = p.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  static const std::set<std::string> known = {".stl", ".obj", ".ply", ".off", ".pcd", ".xyz", ".pts", ".3ds", ".dae", ".gltf", ".glb", ".fbx"};
  return known.count(ext) > 0;
}

// Files, folders (every scan file inside, recursively, sorted) and quoted globs, in the order given.
// An input that names nothing (a missing file, a pattern that matches nothing, a folder without scans)
// is bad usage: a CliError before any work, so that a typo never converts half a batch.
std::vector<std::string> expand_inputs(const std::vector<std::string>& inputs) {
  std::vector<std::string> missing;
  std::vector<std::string> files;
  for (const std::string& in : inputs) {
    if (in.find_first_of("*?[") != std::string::npos && !fs::exists(in)) {
      glob_t g{};
      const size_t before = files.size();
      if (::glob(in.c_str(), 0, nullptr, &g) == 0)
        for (size_t i = 0; i < g.gl_pathc; ++i)
          if (!fs::is_directory(g.gl_pathv[i])) files.emplace_back(g.gl_pathv[i]);
      if (files.size() == before) missing.push_back(in + ": no file matches this pattern");
      globfree(&g);
    } else if (fs::is_directory(in)) {
      std::vector<std::string> found;
      for (const auto& e : fs::recursive_directory_iterator(in, fs::directory_options::skip_permission_denied))
        if (e.is_regular_file() && is_scan_extension(e.path())) found.push_back(e.path().string());
      std::sort(found.begin(), found.end());
      if (found.empty()) missing.push_back(in + ": folder holds no scan files (.stl .obj .ply .off .pcd .xyz)");
      files.insert(files.end(), found.begin(), found.end());
    } else {
      std::error_code ec;
      if (!fs::exists(fs::symlink_status(in, ec))) missing.push_back(in + ": no such file");
      files.push_back(in);  // other unreadable files fail in the reader with a message naming them
    }
  }
  if (!missing.empty())
    throw CliError(missing.front() + (missing.size() > 1 ? " (and " + std::to_string(missing.size() - 1) + " more)" : ""));
  return files;
}

int run(Args& args) {
  const std::string out_dir = args.required("out");
  scan::ConvertOptions opt;
  opt.units = args.value_or("units", "auto");
  opt.max_faces = static_cast<int>(args.integer_in("max-faces", 40, 4, 1000));
  if (auto t = args.value("tolerance")) opt.tolerance = parse_number(*t, "--tolerance");
  opt.min_face_fraction = args.number("min-face-fraction", 0.005);
  if (auto a = args.value("angle")) opt.angle_deg = parse_number(*a, "--angle");
  args.flag("compare-hull");  // accepted for old scripts: the hull's figures are always written
  const bool html = args.flag("html");
  const bool quiet = args.flag("quiet");
  args.finish();
  if (args.positionals().empty()) throw CliError("expected one or more INPUT files, folders or globs (see --help)");
  if (opt.units != "m" && opt.units != "mm" && opt.units != "auto") throw CliError("--units: expected m, mm or auto, got '" + opt.units + "'");
  if (opt.max_faces < 4 || opt.max_faces > 1000) throw CliError("--max-faces: expected 4..1000, got " + std::to_string(opt.max_faces));
  if (opt.tolerance && !(*opt.tolerance > 0 && *opt.tolerance < 1)) throw CliError("--tolerance: expected 0 < REL < 1 (relative to r_eq)");
  if (!(opt.min_face_fraction >= 0 && opt.min_face_fraction < 0.2)) throw CliError("--min-face-fraction: expected 0 <= F < 0.2");
  if (opt.angle_deg && !(*opt.angle_deg >= 2 && *opt.angle_deg <= 45)) throw CliError("--angle: expected 2..45 degrees");

  const std::vector<std::string> files = expand_inputs(args.positionals());
  // The outputs must not replace a scan, nor land where the next run would read them as scans.
  std::vector<std::string> inputs = args.positionals();
  inputs.insert(inputs.end(), files.begin(), files.end());
  io::check_output_apart(out_dir, inputs);
  io::OutputSet outputs(out_dir);
  std::vector<std::string> failures;
  io::ShapeSet set;
  set.provenance = io::make_provenance();
  nlohmann::json options = {{"units", opt.units}, {"max_faces", opt.max_faces},
                            {"tolerance", opt.tolerance ? nlohmann::json(*opt.tolerance) : nlohmann::json(nullptr)},
                            {"min_face_fraction", opt.min_face_fraction},
                            {"angle_deg", opt.angle_deg ? nlohmann::json(*opt.angle_deg) : nlohmann::json(nullptr)},
                            {"default_tolerance", scan::kDefaultToleranceRel}};
  set.provenance["command"] = "convert";
  set.provenance["options"] = options;
  nlohmann::json sources = nlohmann::json::array(), records = nlohmann::json::array();
  std::vector<scan::HtmlRock> pictures;
  std::set<std::string> stems;
  for (const std::string& file : files) {
    try {
      scan::ConvertResult r = scan::convert_scan(file, opt);
      std::string stem = fs::path(file).stem().string();
      for (int k = 2; stems.count(stem); ++k) stem = fs::path(file).stem().string() + "_" + std::to_string(k);
      stems.insert(stem);
      io::write_off(r.polyhedron, outputs.path(stem + ".off"));
      r.record["output"] = stem + ".off";
      r.record["name"] = stem;
      nlohmann::json attributes = {{"source_file", file},       {"units_read", r.record["units"]},
                                   {"rms_rel", r.record["rms_rel"]}, {"hausdorff_rel", r.record["hausdorff_rel"]}};
      set.shapes.push_back({stem, r.polyhedron, attributes});
      sources.push_back(file);
      if (!quiet) {
        // The scan's convex hull beside each figure: the trivial fit the polyhedron should beat.
        std::cout << file << ": " << r.record["faces"].get<int>() << " faces, rms " << r.record["rms_rel"].get<double>() * 100
                  << " % r_eq (convex hull " << r.record["hull_rms_rel"].get<double>() * 100 << " %), Hausdorff "
                  << r.record["hausdorff_rel"].get<double>() * 100 << " % r_eq (convex hull "
                  << r.record["hull_hausdorff_rel"].get<double>() * 100 << " %)";
        for (const auto& w : r.record["warnings"]) std::cout << "; " << w.get<std::string>();
        std::cout << "\n";
      }
      if (html) pictures.push_back({stem, std::move(r.scan), r.polyhedron, r.record});
      records.push_back(std::move(r.record));
    } catch (const std::exception& e) {
      // IoError / GeometryError name the file already; anything else gets the name here.
      std::string what = io::printable(e.what());
      if (what.find(io::printable(file)) == std::string::npos) what = io::printable(file) + ": " + what;
      failures.push_back(what);
      records.push_back({{"input", file}, {"error", what}});
    }
  }
  set.provenance["sources"] = sources;
  if (!set.shapes.empty()) io::write_shape_set(set, outputs.path("shapes.shapes.json"));
  nlohmann::json report = {{"tool", "ballast convert"}, {"tool_version", BALLAST_VERSION}, {"options", options},
                           {"converted", set.shapes.size()}, {"failed", failures.size()}, {"records", records}};
  // Input paths are not always UTF-8 (old file systems): replaced, not a failure to write the report.
  io::write_file_atomically(outputs.path("convert.json"), [&](std::ostream& o) {
    o << report.dump(1, ' ', false, nlohmann::json::error_handler_t::replace) << "\n";
  });
  if (html && !pictures.empty()) scan::write_scan_html(pictures, outputs.path("index.html"));
  outputs.commit();
  for (const std::string& f : failures) std::cerr << "ballast convert: " << f << "\n";
  if (!quiet)
    std::cout << "converted " << set.shapes.size() << " of " << files.size() << " inputs into " << out_dir
              << (failures.empty() ? "" : "; " + std::to_string(failures.size()) + " failed") << "\n";
  return failures.empty() ? 0 : 1;
}

}  // namespace

const Command kConvert{
    "convert", "convert scans (meshes, point clouds) into convex polyhedra",
    "usage: ballast convert INPUT... --out DIR [--units m|mm|auto] [--max-faces N] [--tolerance REL]\n"
    "                       [--min-face-fraction F] [--angle DEG] [--html] [--quiet]\n\n"
    "INPUT: scan files (STL ascii/binary, OBJ, PLY, OFF meshes; PCD, faceless PLY, XYZ text as point\n"
    "clouds), folders (all scan files inside) or quoted globs. Per input: weld by position, repair and orient,\n"
    "report holes and non-manifold edges (clouds: outlier removal, normal estimation); grow planar regions;\n"
    "fit a least-squares plane per region, or for rough rocks cluster the surface into planes; intersect the\n"
    "half-spaces; drop faces below F of the surface (default 0.005) and the smallest until at most N remain\n"
    "(default 40). The number of faces is chosen by fidelity: the coarsest fit (region growing from 15 degrees\n"
    "down by 0.75 per try, then clustering into 6..N planes) whose rms distance to the scan is at most the\n"
    "scan's convex hull's and at most 0.03 r_eq; a rock whose best fit misses that gets a warning naming both.\n"
    "--tolerance REL instead: the coarsest segmentation (angle DEG or 15, shrinking by 0.75 per try) whose rms is\n"
    "at most REL r_eq. --angle DEG alone: that one segmentation. --units auto (default) reads a file whose\n"
    "bounding-box diagonal exceeds 2 as millimetres, else metres. Writes DIR/<stem>.off, DIR/shapes.shapes.json\n"
    "(all, with provenance) and DIR/convert.json (one record per input: faces, volumes, r_eq_m, rms_rel and\n"
    "hausdorff_rel of the polyhedron and hull_rms_rel, hull_hausdorff_rel of the hull, over r_eq; selection;\n"
    "outliers removed and their distance; warnings; a failed input has input and error: docs/convert.md).\n"
    "--html writes DIR/index.html: scan and polyhedron side by side per rock. Exit code 1 if any input failed;\n"
    "2, before any work, if an INPUT names nothing or DIR holds an input or lies inside an input folder.\n"
    "DIR appears complete or not at all (files already in it that this run does not write are kept).\n"
    "(--compare-hull is accepted and changes nothing: the hull's figures are always written.)\n",
    run,
    {"compare-hull", "html", "quiet"}};

}  // namespace ballast::cli
