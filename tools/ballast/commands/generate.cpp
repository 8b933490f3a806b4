// `ballast generate`: random rocks as cells of a periodic hard-core Voronoi tessellation, sized to a
// sieve interval, written as a native shape set (and OFF files on request) with every setting
// recorded in the provenance. The library does the work (libshape/src/generate/).
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <stdexcept>

#include "../commands.h"
#include "ballast/shape/generate/generator.h"
#include "ballast/shape/generate/match.h"
#include "ballast/shape/generate/nuclei.h"
#include "ballast/shape/io/number_text.h"
#include "ballast/shape/io/off.h"
#include "ballast/shape/io/shape_set.h"

namespace ballast::cli {
namespace {

// "22/32" (mm) -> metres; one clear line for an empty, malformed or inverted interval.
std::pair<double, double> parse_grading_m(const std::string& text) {
  const std::string expected =
      "--grading: expected LOWER/UPPER sieve sizes in mm with 0 < LOWER < UPPER (e.g. 22/32), got '" + text + "'";
  const auto slash = text.find('/');
  if (text.empty() || slash == std::string::npos) throw CliError(expected);
  double lo = 0.0, hi = 0.0;
  try {
    lo = parse_number(text.substr(0, slash), "--grading lower sieve");
    hi = parse_number(text.substr(slash + 1), "--grading upper sieve");
  } catch (const CliError&) {
    throw CliError(expected);
  }
  if (!(lo > 0.0 && lo < hi)) throw CliError(expected);
  return {lo * 1e-3, hi * 1e-3};
}

int run(Args& args) {
  generate::GeneratorSettings s;
  const auto count = args.value("count");
  const auto mass = args.value("mass");
  const std::string grading = args.value_or("grading", "22/32");
  const std::string form = args.value_or("form", "equant");
  const std::string out_dir = args.value_or("out", "");
  s.hard_core_ratio = args.number("hard-core", s.hard_core_ratio);
  s.density_kg_m3 = args.number("density", s.density_kg_m3);
  const long seed = args.integer("seed", 1);
  const bool write_off = args.flag("off");
  const auto match = args.value("match");
  args.finish();
  if (!args.positionals().empty()) throw CliError("unexpected argument '" + args.positionals()[0] + "' (see --help)");
  if (count.has_value() == mass.has_value()) throw CliError("give exactly one of --count N and --mass KG");
  if (count) {
    s.count = parse_integer(*count, "--count");
    if (s.count <= 0) throw CliError("--count: expected a positive integer, got " + *count);
    // Every rock is held in memory (a few kB each) before the set is written.
    if (s.count > 10'000'000) throw CliError("--count: expected at most 10000000 rocks per set, got " + *count);
  } else {
    s.mass_kg = parse_number(*mass, "--mass");
    if (!(s.mass_kg > 0.0)) throw CliError("--mass: expected a positive mass in kg, got " + *mass);
  }
  std::tie(s.sieve_lower_m, s.sieve_upper_m) = parse_grading_m(grading);
  try {
    s.form = generate::parse_form_spec(form);
  } catch (const std::invalid_argument& e) {
    throw CliError(std::string("--form: ") + e.what());
  }
  if (!(s.hard_core_ratio >= 0.0 && s.hard_core_ratio <= generate::kMaxHardCoreRatio))
    throw CliError(
        "--hard-core: expected a ratio of the minimum nucleus distance to the mean spacing from 0 to 0.85, got " +
        io::exact_decimal(s.hard_core_ratio));
  if (!(s.density_kg_m3 > 0.0)) throw CliError("--density: expected a positive density in kg/m^3");
  if (seed < 0) throw CliError("--seed: expected a non-negative integer, got " + std::to_string(seed));
  s.seed = static_cast<std::uint64_t>(seed);
  if (out_dir.empty()) throw CliError("--out DIR is required");
  nlohmann::json match_record;
  if (match) {
    ShapeStatistics target;
    try {
      for (const auto& e : io::read_shapes_any(*match).shapes) target.add(e.shape);
    } catch (const std::exception& e) {
      throw CliError(std::string("--match: ") + e.what());
    }
    if (target.rocks() == 0) throw CliError("--match: " + *match + " holds no shapes");
    generate::MatchResult m;
    try {
      m = generate::match_settings(target, s);
    } catch (const std::invalid_argument& e) {
      throw CliError(std::string("--") + e.what());
    }
    std::printf("matched %s (%zu rocks) in %d evaluations; Kolmogorov-Smirnov distance per statistic:\n",
                match->c_str(), target.rocks(), m.evaluations);
    std::printf("  %-20s %8s %8s\n", "statistic", "before", "after");
    for (size_t i = 0; i < m.distance_before.size(); ++i)
      std::printf("  %-20s %8.4f %8.4f\n", m.distance_before[i].name.c_str(), m.distance_before[i].ks,
                  m.distance_after[i].ks);
    std::printf("  %-20s %8.4f %8.4f\n", "sum", m.total_before, m.total_after);
    std::printf("settings found: hard-core ratio %.4f, I/L centre %.4f, S/I centre %.4f (was %.4f, %.4f, %.4f)\n",
                m.after.hard_core_ratio, m.after.elongation_centre, m.after.flatness_centre, m.before.hard_core_ratio,
                m.before.elongation_centre, m.before.flatness_centre);
    const long count_wanted = s.count;
    const double mass_wanted = s.mass_kg;
    s = m.settings;
    s.count = count_wanted, s.mass_kg = mass_wanted;
    match_record = m.to_json();
    match_record["target"] = *match;
    match_record["target_rocks"] = target.rocks();
  }

  generate::GeneratorReport report;
  std::vector<generate::GeneratedRock> rocks;
  try {
    rocks = generate::generate_rocks(s, &report);
  } catch (const std::invalid_argument& e) {
    throw CliError(e.what());
  }
  std::error_code ec;
  std::filesystem::create_directories(out_dir, ec);
  if (ec) throw CliError("--out: cannot create directory '" + out_dir + "': " + ec.message());
  io::ShapeSet set = generate::make_shape_set(rocks, s, report);
  if (match) {
    set.provenance["match"] = match_record;
    // The class keeps its name, but its ranges are the fitted ones, not the documented defaults.
    set.provenance["generator"]["form"]["fitted_by_match"] = true;
  }
  const std::string set_path = (std::filesystem::path(out_dir) / "rocks.shapes.json").string();
  io::write_shape_set(set, set_path);
  if (write_off) {
    const auto off_dir = std::filesystem::path(out_dir) / "off";
    std::filesystem::create_directories(off_dir, ec);
    if (ec) throw CliError("--off: cannot create directory '" + off_dir.string() + "': " + ec.message());
    for (const auto& e : set.shapes) io::write_off(e.shape, (off_dir / (e.name + ".off")).string());
  }
  std::printf("wrote %zu rocks (%.3f kg; %ld equant, %ld flat, %ld elongated) to %s%s\n", rocks.size(),
              report.total_mass_kg, report.equant, report.flat, report.elongated, set_path.c_str(),
              write_off ? " and off/*.off" : "");
  std::printf("cells drawn %ld, rejected: %ld too few vertices, %ld slivers, %ld invalid meshes, %ld outside grading\n",
              report.cells_drawn, report.rejected_too_few_vertices, report.rejected_sliver,
              report.rejected_invalid_mesh, report.rejected_grading);
  return 0;
}

}  // namespace

const Command kGenerate{
    "generate",
    "random rocks from a hard-core Voronoi tessellation, sized to a sieve interval",
    "usage: ballast generate (--count N | --mass KG) --out DIR [--grading 22/32] [--form F] [--seed S]\n"
    "                        [--hard-core R] [--density KG_M3] [--off] [--match SET]\n\n"
    "Each rock is one cell of a periodic Voronoi tessellation of nuclei placed with a minimum distance\n"
    "(random sequential addition). The cell is scaled along its principal axes for form, rotated by a\n"
    "uniformly distributed random rotation and scaled so that its sieve size (the intermediate extent of\n"
    "its minimal-width box) is uniform in the grading interval: every rock passes the upper sieve and is\n"
    "retained on the lower. Cells with fewer than 8 vertices or S/L < 0.15 are rejected and counted.\n\n"
    "  --count N         number of rocks; or\n"
    "  --mass KG         total mass (the last rock crosses it)\n"
    "  --grading D/D     sieve interval in mm (default 22/32)\n"
    "  --form F          equant (I/L, S/I ~ U(0.7,1)), flat (S/I ~ U(0.4,0.6)), elongated (I/L ~ U(0.4,0.6)),\n"
    "                    or mixed:RATIO (each rock flat with probability RATIO, else equant). Default equant.\n"
    "  --hard-core R     minimum nucleus distance / mean spacing, 0 to 0.85 (0: Poisson-Voronoi). Default 0.6\n"
    "  --density KG_M3   for masses (default 2700)\n"
    "  --seed S          mt19937_64 seed (default 1); the same seed gives byte-identical files\n"
    "  --out DIR         writes DIR/rocks.shapes.json (provenance: every setting and the rejection counts;\n"
    "                    attributes per rock: form, imposed ratios, sieve_size_m, mass_kg)\n"
    "  --off             also writes DIR/off/<rock>.off\n"
    "  --match SET       first search the hard-core ratio and the centres of the form class's I/L and S/I\n"
    "                    ranges so that the rocks match SET on face and vertex counts, face-area fractions,\n"
    "                    face and dihedral angles, elongation and flatness (Kolmogorov-Smirnov distances,\n"
    "                    summed; fixed seed); prints and records the distances before and after and the\n"
    "                    settings found, then generates with them. Needs a single --form class.\n",
    run,
    {"off"}};

}  // namespace ballast::cli
