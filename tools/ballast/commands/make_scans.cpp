// `ballast make-scans --out DIR --count N --seed S ...`: synthetic scans with ground truth, for the
// tests, the benchmarks and the bundled scans/ folder (see scans/README.md).
#include <array>
#include <cmath>
#include <filesystem>
#include <iostream>

#include "../commands.h"
#include "ballast/shape/generate/generator.h"
#include "ballast/shape/generate/nuclei.h"
#include "ballast/shape/io/atomic_file.h"
#include "ballast/shape/io/number_text.h"
#include "ballast/shape/io/output_set.h"
#include "ballast/shape/scan/synthetic_scan.h"
#include "ballast/shape/shape_stats/descriptors.h"
#include "ballast/shape/shape_stats/sieve_size.h"
#include "generator_options.h"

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

// --form: one class for every rock, "mixed" (equant, flat, elongated in turn) or "mix:E:F:G", weights of
// the three classes (e.g. mix:2:1:1).
std::array<double, 3> parse_form_weights(const std::string& text) {
  if (text == "equant") return {1, 0, 0};
  if (text == "flat") return {0, 1, 0};
  if (text == "elongated") return {0, 0, 1};
  if (text == "mixed") return {1, 1, 1};
  const std::string expected =
      "--form: expected equant, flat, elongated, mixed or mix:E:F:G (non-negative weights of equant, flat and "
      "elongated rocks, not all 0, e.g. mix:2:1:1), got '" +
      text + "'";
  if (text.rfind("mix:", 0) != 0) throw CliError(expected);
  std::array<double, 3> w{};
  size_t at = 4;
  for (int k = 0; k < 3; ++k) {
    const size_t colon = k < 2 ? text.find(':', at) : text.size();
    if (colon == std::string::npos) throw CliError(expected);
    try {
      w[k] = parse_number(text.substr(at, colon - at), "--form weight");
    } catch (const CliError&) {
      throw CliError(expected);
    }
    if (!(w[k] >= 0 && w[k] <= 1e6)) throw CliError(expected);
    at = colon + 1;
  }
  if (at <= text.size() || w[0] + w[1] + w[2] <= 0) throw CliError(expected);
  return w;
}

// The class of rock i: the one furthest behind its share after rocks 0..i-1 (ties: equant, flat,
// elongated), so every prefix of the set holds the stated mixture as closely as whole rocks can, and
// rock i's class depends only on i and the weights.
// `rank` receives how many rocks before i have the same class.
int form_class_of(long i, const std::array<double, 3>& w, long* rank) {
  const double total = w[0] + w[1] + w[2];
  std::array<long, 3> taken{};
  int c = 0;
  for (long j = 0; j <= i; ++j) {
    double best = -1e300;
    for (int k = 0; k < 3; ++k) {
      const double deficit = w[k] / total * static_cast<double>(j + 1) - static_cast<double>(taken[k]);
      if (w[k] > 0 && deficit > best + 1e-12) best = deficit, c = k;
    }
    ++taken[c];
  }
  *rank = taken[c] - 1;
  return c;
}

// The radical inverse of i in a prime base: the Halton sequence, an even cover of [0, 1).
double radical_inverse(long i, int base) {
  double f = 1.0, r = 0.0;
  for (; i > 0; i /= base) {
    f /= base;
    r += f * static_cast<double>(i % base);
  }
  return r;
}

int run(Args& args) {
  const std::string out_dir = args.required("out");
  const long count = args.integer_in("count", 12, 1, 100000);
  const std::uint64_t seed = args.seed("seed", 1);
  const std::string rocks_opt = args.value_or("rocks", "tangent");
  const auto triangles_opt = args.value("triangles");
  const auto noise_opt = args.value("noise");
  const auto faces_opt = args.value("faces");
  const std::string units = args.value_or("units", "mixed");
  const std::string format_opt = args.value_or("format", "mixed");
  const std::string form_opt = args.value_or("form", "mixed");
  const double min_face_fraction = args.number("min-face-fraction", 0.0);
  const bool holes_given = args.value("holes").has_value();
  const long holes_fixed = args.integer_in("holes", 0, 0, scan::kMaxSyntheticHoles);
  const auto r_eq_opt = args.value("r-eq-mm");
  const auto min_crease_opt = args.value("min-crease");
  // The Voronoi generator's settings (rocks voronoi): as `ballast generate` takes them.
  const auto grading_opt = args.value("grading");
  generate::GeneratorSettings voronoi;
  voronoi.count = 1;
  const auto hard_core_opt = args.value("hard-core");
  const auto chips_opt = args.value("chips");
  const auto chip_spread_opt = args.value("chip-spread");
  const auto chip_depth = args.value("chip-depth");
  const auto regularise_opt = args.value("regularise");
  args.finish();
  if (!args.positionals().empty()) throw CliError("unexpected argument '" + args.positionals()[0] + "' (see --help)");
  if (rocks_opt != "tangent" && rocks_opt != "voronoi")
    throw CliError("--rocks: expected tangent or voronoi, got '" + rocks_opt + "'");
  const bool tangent = rocks_opt == "tangent";
  const std::pair<const char*, bool> voronoi_only[] = {
      {"grading", grading_opt.has_value()},   {"hard-core", hard_core_opt.has_value()},
      {"chips", chips_opt.has_value()},       {"chip-spread", chip_spread_opt.has_value()},
      {"chip-depth", chip_depth.has_value()}, {"regularise", regularise_opt.has_value()}};
  const std::pair<const char*, bool> tangent_only[] = {{"faces", faces_opt.has_value()},
                                                       {"r-eq-mm", r_eq_opt.has_value()}};
  for (const auto& [o, given] : voronoi_only)
    if (tangent && given)
      throw CliError(std::string("--") + o + ": only with --rocks voronoi (a setting of the Voronoi generator)");
  for (const auto& [o, given] : tangent_only)
    if (!tangent && given)
      throw CliError(
          std::string("--") + o +
          ": only with --rocks tangent (a Voronoi rock's faces come from its cell and chips, its size from --grading)");
  const auto [faces_lo, faces_hi] = parse_range(faces_opt.value_or("8:30"), "--faces");
  const double r_eq_mm = r_eq_opt ? parse_number(*r_eq_opt, "--r-eq-mm") : 25.0;
  if (faces_lo < 4 || faces_hi < faces_lo || faces_hi > 200) throw CliError("--faces: expected MIN:MAX with 4 <= MIN <= MAX <= 200");
  if (units != "m" && units != "mm" && units != "mixed") throw CliError("--units: expected m, mm or mixed, got '" + units + "'");
  if (format_opt != "stl" && format_opt != "ply" && format_opt != "obj" && format_opt != "mixed")
    throw CliError("--format: expected stl, ply, obj or mixed, got '" + format_opt + "'");
  const std::array<double, 3> form_weights = parse_form_weights(form_opt);
  if (!(min_face_fraction >= 0 && min_face_fraction < 0.05)) throw CliError("--min-face-fraction: expected 0 <= F < 0.05");
  // Sizes from 1 um to 100 m: beyond, the files' coordinates leave the range readers accept (+-1e9).
  if (!(r_eq_mm >= 1e-3 && r_eq_mm <= 1e5))
    throw CliError("--r-eq-mm: expected a mean r_eq from 0.001 to 100000 mm, got " + io::exact_decimal(r_eq_mm));
  // Tangent rocks are redrawn below 10 degrees (a fainter crease under the noise is no face a scan
  // shows); Voronoi rocks are the generator's as they are, faint creases included, as real rocks have them.
  const double min_crease_deg = min_crease_opt ? parse_number(*min_crease_opt, "--min-crease") : tangent ? 10.0 : 0.0;
  if (!(min_crease_deg >= 0 && min_crease_deg <= scan::kMaxSyntheticCreaseDeg))
    throw CliError("--min-crease: expected 0 to " + io::exact_decimal(scan::kMaxSyntheticCreaseDeg) +
                   " degrees, got " + io::exact_decimal(min_crease_deg));
  const double regularise_fraction = regularise_opt ? parse_number(*regularise_opt, "--regularise")
                                     : tangent      ? 0.0
                                                    : 0.01;
  if (!(regularise_fraction >= 0 && regularise_fraction < 0.05)) throw CliError("--regularise: expected 0 <= F < 0.05");
  const long fixed_triangles = triangles_opt ? parse_integer_in(*triangles_opt, "--triangles", 80, 50'000'000) : 0;
  const double fixed_noise = noise_opt ? parse_number(*noise_opt, "--noise") : -1;
  if (noise_opt && !(fixed_noise >= 0 && fixed_noise <= 0.1)) throw CliError("--noise: expected 0..0.1 (relative to r_eq)");
  if (!tangent) {
    std::tie(voronoi.sieve_lower_m, voronoi.sieve_upper_m) = parse_grading_m(grading_opt.value_or("22/32"));
    if (hard_core_opt) voronoi.hard_core_ratio = parse_number(*hard_core_opt, "--hard-core");
    if (chips_opt) voronoi.chips.mean_count = parse_number(*chips_opt, "--chips");
    if (chip_spread_opt) voronoi.chips.count_spread = parse_number(*chip_spread_opt, "--chip-spread");
    if (chip_depth) std::tie(voronoi.chips.depth_lo, voronoi.chips.depth_hi) = parse_chip_depth(*chip_depth);
    if (!(voronoi.hard_core_ratio >= 0.0 && voronoi.hard_core_ratio <= generate::kMaxHardCoreRatio))
      throw CliError(
          "--hard-core: expected a ratio of the minimum nucleus distance to the mean spacing from 0 to 0.85, got " +
          io::exact_decimal(voronoi.hard_core_ratio));
    try {
      generate::validate_chip_settings(voronoi.chips);
    } catch (const std::invalid_argument& e) {
      throw CliError(std::string("--chips, --chip-spread: ") + e.what());
    }
  }

  io::OutputSet outputs(out_dir);  // refuses an existing file as --out before any work
  static const char* kFormats[] = {"stl", "ply", "obj"};
  static const scan::ScanForm kForms[] = {scan::ScanForm::Equant, scan::ScanForm::Flat, scan::ScanForm::Elongated};
  for (long i = 0; i < count; ++i) {
    // Each rock has its own stream, so rock i is the same whatever --count is.
    const uint64_t stream =
        static_cast<uint64_t>(seed) * 0x9E3779B97F4A7C15ull + static_cast<uint64_t>(i) * 0xBF58476D1CE4E5B9ull + 1;
    Rng rng(stream);
    scan::SyntheticScanSpec spec;
    long rank = 0;
    const int form_class = form_class_of(i, form_weights, &rank);
    spec.form = kForms[form_class];
    if (tangent)
      spec.faces =
          static_cast<int>(faces_lo + std::min<long>(faces_hi - faces_lo,
                                                     static_cast<long>(uniform01(rng) * (faces_hi - faces_lo + 1))));
    // Log-uniform 5k..50k triangles unless fixed: dense like a scanner, small enough to commit.
    spec.triangles = triangles_opt ? static_cast<int>(fixed_triangles) : static_cast<int>(5000 * std::pow(10.0, uniform01(rng)));
    spec.noise_rel = noise_opt ? fixed_noise : 0.002 + 0.008 * uniform01(rng);
    spec.holes = holes_given ? static_cast<int>(holes_fixed) : (i % 4 == 3 ? 1 + static_cast<int>(i % 2) : 0);
    spec.min_crease_deg = min_crease_deg;
    if (tangent) spec.r_eq_m = r_eq_mm * 1e-3 * (0.7 + 0.6 * uniform01(rng));
    scan::SyntheticScan s;
    nlohmann::json rock_record;
    for (int attempt = 0;; ++attempt) {
      if (tangent) {
        s = scan::make_synthetic_scan(rng, spec);
        rock_record = {{"generator", "random tangent planes (random_tangent_polyhedron)"}};
      } else {
        // One rock of the Voronoi generator, of this rock's class, from a generator seed of its own
        // (redrawn from the next seed while the rock has a crease fainter than --min-crease or a face
        // below --min-face-fraction).
        generate::GeneratorSettings g = voronoi;
        g.form.kind = form_class == 0   ? generate::FormSpec::Kind::equant
                      : form_class == 1 ? generate::FormSpec::Kind::flat
                                        : generate::FormSpec::Kind::elongated;
        // Zingg's classes, adjacent at his 2/3 boundary: a set's forms are a continuum, as in a real
        // sample, not three clusters with gaps between them (the generator's defaults leave 0.6-0.7 empty).
        // The imposed ratios are the rank-th point of a Halton sequence (bases 2, 3) over the class's
        // ranges, not random draws: a dozen rocks then cover their classes evenly instead of clumping.
        const double zingg = 2.0 / 3.0;
        const generate::AspectRange wide{zingg, 1.0}, narrow{0.4, zingg};
        const generate::FormDistribution ranges = form_class == 0   ? generate::FormDistribution{wide, wide}
                                                  : form_class == 1 ? generate::FormDistribution{wide, narrow}
                                                                    : generate::FormDistribution{narrow, wide};
        const double e =
            ranges.elongation.lo + (ranges.elongation.hi - ranges.elongation.lo) * radical_inverse(rank + 1, 2);
        const double f = ranges.flatness.lo + (ranges.flatness.hi - ranges.flatness.lo) * radical_inverse(rank + 1, 3);
        g.form.equant = g.form.flat = g.form.elongated = {{e, e}, {f, f}};
        g.seed = stream ^ (static_cast<uint64_t>(attempt) * 0x94D049BB133111EBull);
        generate::GeneratedRock rock = generate::generate_rocks(g).front();
        if (regularise_fraction > 0) {
          // Faces a scan cannot show are dropped before scanning (their neighbours grow over them), and
          // the rock is rescaled to the sieve size the generator drew.
          SmallFaceFilter filter;
          filter.min_face_area_fraction = regularise_fraction;
          const ConvexPolyhedron r = regularised(rock.shape, filter);
          rock.shape = r.scaled(Vec3::Constant(rock.sieve_size_m / minimal_width_box(r).intermediate_m));
        }
        if (scan::smallest_crease_deg(rock.shape) < min_crease_deg) {
          if (attempt > 2000)
            throw CliError("could not draw a Voronoi rock whose creases are all >= --min-crease " +
                           io::exact_decimal(min_crease_deg) + " degrees");
          continue;
        }
        s = scan::make_synthetic_scan_of(rng, rock.shape, spec);
        rock_record = {{"generator", "ballast generate (Voronoi cells, libshape/src/generate)"},
                       {"settings", generate::to_json(g)},
                       {"redraws", attempt},
                       {"form_class", generate::form_name(rock.form.form)},
                       {"imposed_elongation_I_over_L", rock.form.elongation},
                       {"imposed_flatness_S_over_I", rock.form.flatness},
                       {"chips", rock.chips},
                       {"regularised_below_surface_fraction", regularise_fraction}};
      }
      if (s.min_face_fraction >= min_face_fraction) break;
      if (attempt > 2000) throw CliError("could not draw a rock with all faces >= --min-face-fraction of the surface");
    }
    spec = s.spec;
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
    truth["rock"] = rock_record;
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
    "make-scans",
    "make synthetic scans of random convex rocks, with ground truth",
    "usage: ballast make-scans --out DIR [--count N] [--seed S] [--rocks tangent|voronoi]\n"
    "                          [--form equant|flat|elongated|mixed|mix:E:F:G] [--triangles T] [--noise REL]\n"
    "                          [--format stl|ply|obj|mixed] [--units m|mm|mixed] [--holes H]\n"
    "                          [--min-face-fraction F] [--min-crease DEG]\n"
    "         tangent rocks:   [--faces MIN:MAX] [--r-eq-mm R]\n"
    "         voronoi rocks:   [--grading LO/HI] [--hard-core R] [--chips MEAN] [--chip-spread W]\n"
    "                          [--chip-depth LO/HI] [--regularise F]\n\n"
    "Draws N random convex rocks, triangulates each densely as a scanner would (T triangles, default\n"
    "log-uniform 5k..50k), adds Gaussian surface noise (REL times r_eq, default uniform 0.002..0.01), cuts\n"
    "holes (H from 0 to 20; default: 1-2 in every 4th rock) and writes DIR/synth_<i>_<form>_f<faces>[_mm].<stl|ply|obj>\n"
    "(binary STL, binary PLY, ascii OBJ; default mixed; units default: every 6th rock in millimetres) beside\n"
    "a .truth.json (planes, volume_m3, r_eq_m, sieve_size_m, face area fractions, the rock's generator).\n"
    "Rock i depends only on S and i. N is 1 to 100000, T 80 to 50000000, S 0 to 2^64-1, H 0 to 20, R 0.001 to\n"
    "100000 mm, DEG at most 45. DIR appears complete or not at all.\n"
    "  --rocks tangent   (default) random tangent planes, so the face count is exact (MIN:MAX, default 8:30),\n"
    "                    stretched by the form's semi-axes, scaled to r_eq around R mm (default 25, +-30 %)\n"
    "  --rocks voronoi   one rock of the Voronoi generator (`ballast generate`, docs/generate.md) per scan:\n"
    "                    a hard-core Voronoi cell (ratio R, default 0.6) given its form (Zingg's classes:\n"
    "                    equant I/L, S/I in 2/3..1; flat S/I in 0.4..2/3; elongated I/L in 0.4..2/3; the k-th\n"
    "                    rock of a class at the k-th point of a Halton sequence over them), chipped at the\n"
    "                    corners (--chips MEAN per rock, default 0; --chip-spread W; --chip-depth LO/HI r_eq,\n"
    "                    default 0.05/0.2), sized so that its sieve size (the intermediate extent of the\n"
    "                    minimal-width box) is uniform in LO/HI mm (default 22/32), and without its faces\n"
    "                    below --regularise F of the surface (default 0.01; 0 keeps them: the converter drops\n"
    "                    faces below 0.5 %, and its fit then regrows the corner they cut)\n"
    "  --form            the class of every rock, `mixed` (equant, flat, elongated in turn) or mix:E:F:G, the\n"
    "                    weights of the three classes; rock i takes the class furthest behind its share\n"
    "  --min-face-fraction F  redraws until every face is at least F of the surface\n"
    "  --min-crease DEG  redraws until adjacent faces differ in direction by at least DEG degrees (default 10\n"
    "                    for tangent rocks: a fainter crease under the noise is no face a scan shows; 0 for\n"
    "                    voronoi rocks, the generator's as they are)\n",
    run,
    {}};

}  // namespace ballast::cli
