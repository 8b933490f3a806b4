// `ballast make-scans --out DIR --count N --seed S ...`: synthetic scans with ground truth, for the
// tests, the benchmarks and the bundled scans/ folder (see scans/README.md).
#include <filesystem>
#include <iostream>

#include "../commands.h"
#include "ballast/shape/io/atomic_file.h"
#include "ballast/shape/io/number_text.h"
#include "ballast/shape/io/output_set.h"
#include "ballast/shape/scan/synthetic_scan.h"

namespace ballast::cli {
namespace {

// "8:30" or "12" -> [lo, hi].
std::pair<long, long> parse_range(const std::string& text, const std::string& what) {
  const auto colon = text.find(':');
  if (colon == std::string::npos) {
    const long v = parse_integer_in(text, what, 4, 200);
    return {v, v};
  }
  return {parse_integer_in(text.substr(0, colon), what, 4, 200), parse_integer_in(text.substr(colon + 1), what, 4, 200)};
}

int run(Args& args) {
  const std::string out_dir = args.required("out");
  const long count = args.integer_in("count", 12, 1, 100000);
  const std::uint64_t seed = args.seed("seed", 1);
  const auto triangles_opt = args.value("triangles");
  const auto noise_opt = args.value("noise");
  const auto [faces_lo, faces_hi] = parse_range(args.value_or("faces", "8:30"), "--faces");
  const std::string units = args.value_or("units", "mixed");
  const std::string format_opt = args.value_or("format", "mixed");
  const std::string form_opt = args.value_or("form", "mixed");
  const double min_face_fraction = args.number("min-face-fraction", 0.0);
  const bool holes_given = args.value("holes").has_value();
  const long holes_fixed = args.integer_in("holes", 0, 0, scan::kMaxSyntheticHoles);
  const double r_eq_mm = args.number("r-eq-mm", 25.0);
  const double min_crease_deg = args.number("min-crease", 10.0);
  args.finish();
  if (faces_hi < faces_lo) throw CliError("--faces: expected MIN:MAX with 4 <= MIN <= MAX <= 200");
  if (units != "m" && units != "mm" && units != "mixed") throw CliError("--units: expected m, mm or mixed, got '" + units + "'");
  if (format_opt != "stl" && format_opt != "ply" && format_opt != "obj" && format_opt != "mixed")
    throw CliError("--format: expected stl, ply, obj or mixed, got '" + format_opt + "'");
  if (form_opt != "equant" && form_opt != "flat" && form_opt != "elongated" && form_opt != "mixed")
    throw CliError("--form: expected equant, flat, elongated or mixed, got '" + form_opt + "'");
  if (!(min_face_fraction >= 0 && min_face_fraction < 0.05)) throw CliError("--min-face-fraction: expected 0 <= F < 0.05");
  // Sizes from 1 um to 100 m: beyond, the files' coordinates leave the range readers accept (+-1e9).
  if (!(r_eq_mm >= 1e-3 && r_eq_mm <= 1e5))
    throw CliError("--r-eq-mm: expected a mean r_eq from 0.001 to 100000 mm, got " + io::exact_decimal(r_eq_mm));
  if (!(min_crease_deg >= 0 && min_crease_deg <= scan::kMaxSyntheticCreaseDeg))
    throw CliError("--min-crease: expected 0 to " + io::exact_decimal(scan::kMaxSyntheticCreaseDeg) +
                   " degrees, got " + io::exact_decimal(min_crease_deg));
  const long fixed_triangles = triangles_opt ? parse_integer_in(*triangles_opt, "--triangles", 80, 50'000'000) : 0;
  const double fixed_noise = noise_opt ? parse_number(*noise_opt, "--noise") : -1;
  if (noise_opt && !(fixed_noise >= 0 && fixed_noise <= 0.1)) throw CliError("--noise: expected 0..0.1 (relative to r_eq)");

  io::OutputSet outputs(out_dir);  // refuses an existing file as --out before any work
  static const char* kFormats[] = {"stl", "ply", "obj"};
  static const scan::ScanForm kForms[] = {scan::ScanForm::Equant, scan::ScanForm::Flat, scan::ScanForm::Elongated};
  for (long i = 0; i < count; ++i) {
    // Each rock has its own stream, so rock i is the same whatever --count is.
    Rng rng(static_cast<uint64_t>(seed) * 0x9E3779B97F4A7C15ull + static_cast<uint64_t>(i) * 0xBF58476D1CE4E5B9ull + 1);
    scan::SyntheticScanSpec spec;
    spec.form = form_opt == "mixed" ? kForms[i % 3] : form_opt == "flat" ? scan::ScanForm::Flat
                : form_opt == "elongated" ? scan::ScanForm::Elongated : scan::ScanForm::Equant;
    spec.faces = static_cast<int>(faces_lo + std::min<long>(faces_hi - faces_lo, static_cast<long>(uniform01(rng) * (faces_hi - faces_lo + 1))));
    // Log-uniform 5k..50k triangles unless fixed: dense like a scanner, small enough to commit.
    spec.triangles = triangles_opt ? static_cast<int>(fixed_triangles) : static_cast<int>(5000 * std::pow(10.0, uniform01(rng)));
    spec.noise_rel = noise_opt ? fixed_noise : 0.002 + 0.008 * uniform01(rng);
    spec.holes = holes_given ? static_cast<int>(holes_fixed) : (i % 4 == 3 ? 1 + static_cast<int>(i % 2) : 0);
    spec.min_crease_deg = min_crease_deg;
    spec.r_eq_m = r_eq_mm * 1e-3 * (0.7 + 0.6 * uniform01(rng));
    scan::SyntheticScan s;
    for (int attempt = 0;; ++attempt) {
      s = scan::make_synthetic_scan(rng, spec);
      if (s.min_face_fraction >= min_face_fraction) break;
      if (attempt > 2000) throw CliError("could not draw a rock with all faces >= --min-face-fraction of the surface");
    }
    const std::string format = format_opt == "mixed" ? kFormats[(i + i / 3) % 3] : format_opt;
    const std::string unit = units == "mixed" ? (i % 6 == 5 ? "mm" : "m") : units;
    const double scale = unit == "mm" ? 1000.0 : 1.0;
    char stem[96];
    std::snprintf(stem, sizeof stem, "synth_%03ld_%s_f%02d%s", i, scan::to_string(spec.form), spec.faces,
                  unit == "mm" ? "_mm" : "");
    const std::string base = outputs.path(stem);
    const std::string scan_path = base + "." + format;
    const std::string shown_path = (std::filesystem::path(out_dir) / stem).string() + "." + format;
    if (format == "stl") scan::write_binary_stl(s.mesh, scan_path, scale);
    else if (format == "ply") scan::write_binary_ply(s.mesh, scan_path, scale);
    else scan::write_ascii_obj(s.mesh, scan_path, scale);
    nlohmann::json truth = scan::truth_json(s, unit);
    truth["scan"]["file"] = std::filesystem::path(scan_path).filename().string();
    truth["generator"] = {{"tool", "ballast make-scans"}, {"tool_version", BALLAST_VERSION}, {"seed", seed}, {"index", i}};
    io::write_file_atomically(base + ".truth.json", [&](std::ostream& o) { o << truth.dump(1) << "\n"; });
    std::cout << shown_path << ": " << spec.faces << " faces, " << s.mesh.triangles.size() << " triangles, noise "
              << spec.noise_rel * 100 << " % r_eq, " << spec.holes << " holes, min face "
              << s.min_face_fraction * 100 << " % of the surface, " << unit << "\n";
  }
  outputs.commit();
  return 0;
}

}  // namespace

const Command kMakeScans{
    "make-scans", "make synthetic scans of random convex rocks, with ground truth",
    "usage: ballast make-scans --out DIR [--count N] [--seed S] [--triangles T] [--noise REL] [--faces MIN:MAX]\n"
    "                          [--form equant|flat|elongated|mixed] [--format stl|ply|obj|mixed]\n"
    "                          [--units m|mm|mixed] [--holes H] [--min-face-fraction F] [--r-eq-mm R]\n"
    "                          [--min-crease DEG]\n\n"
    "Draws N random convex polyhedra (random tangent planes, so the face count is exact; default 8:30 faces;\n"
    "forms cycle equant, flat, elongated), triangulates each densely as a scanner would (T triangles, default\n"
    "log-uniform 5k..50k), adds Gaussian surface noise (REL times r_eq, default uniform 0.002..0.01), cuts\n"
    "holes (H from 0 to 20; default: 1-2 in every 4th rock) and writes DIR/synth_<i>_<form>_f<faces>[_mm].<stl|ply|obj>\n"
    "(binary STL, binary PLY, ascii OBJ; default mixed; units default: every 6th rock in millimetres) beside\n"
    "a .truth.json (planes, volume_m3, r_eq_m, face area fractions). R is the mean r_eq in mm (default 25;\n"
    "0.001 to 100000). N is 1 to 100000, T 80 to 50000000, S 0 to 2^64-1. DIR appears complete or not at all.\n"
    "Rock i depends only on S and i. --min-face-fraction redraws until every face is at least F of the surface;\n"
    "--min-crease (default 10, at most 45) redraws until adjacent faces differ in direction by at least DEG degrees.\n",
    run,
    {}};

}  // namespace ballast::cli
