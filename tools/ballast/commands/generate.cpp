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
#include "ballast/shape/io/output_set.h"
#include "ballast/shape/io/shape_set.h"
#include "generator_options.h"

namespace ballast::cli {
namespace {

void print_distance_table(const generate::MatchResult& m) {
  const bool check = !m.check_before.empty();
  std::printf("  %-20s %8s %8s%s\n", "statistic", "before", "after", check ? "    check: before    after" : "");
  for (size_t i = 0; i < m.distance_before.size(); ++i) {
    std::printf("  %-20s %8.4f %8.4f", m.distance_before[i].name.c_str(), m.distance_before[i].ks,
                m.distance_after[i].ks);
    if (check) std::printf("  %15.4f %8.4f", m.check_before[i].ks, m.check_after[i].ks);
    std::printf("\n");
  }
  std::printf("  %-20s %8.4f %8.4f", "sum", m.total_before, m.total_after);
  if (check) std::printf("  %15.4f %8.4f", m.check_total_before, m.check_total_after);
  std::printf("\n");
}

int run(Args& args) {
  generate::GeneratorSettings s;
  const auto count = args.value("count");
  const auto mass = args.value("mass");
  const std::string grading = args.value_or("grading", "22/32");
  const std::string form = args.value_or("form", "equant");
  const std::string out_dir = args.value_or("out", "");
  s.hard_core_ratio = args.number("hard-core", s.hard_core_ratio);
  s.chips.mean_count = args.number("chips", s.chips.mean_count);
  s.chips.count_spread = args.number("chip-spread", s.chips.count_spread);
  const auto chip_depth = args.value("chip-depth");
  generate::MatchOptions match_options;
  match_options.filter.min_face_area_fraction =
      args.number("min-face-fraction", match_options.filter.min_face_area_fraction);
  match_options.filter.min_edge_length_ratio = args.number("min-edge-ratio", match_options.filter.min_edge_length_ratio);
  const long match_evaluations = args.integer_in("match-evaluations", match_options.max_evaluations, 1, 100000);
  s.density_kg_m3 = args.number("density", s.density_kg_m3);
  s.seed = args.seed("seed", 1);
  const bool write_off = args.flag("off");
  const auto match = args.value("match");
  args.finish();
  if (!args.positionals().empty()) throw CliError("unexpected argument '" + args.positionals()[0] + "' (see --help)");
  if (count.has_value() == mass.has_value()) throw CliError("give exactly one of --count N and --mass KG");
  if (count) {
    // Every rock is held in memory (a few kB each) before the set is written.
    s.count = parse_integer_in(*count, "--count", 1, generate::kMaxRocks);
  } else {
    s.mass_kg = parse_number(*mass, "--mass");
    if (!(s.mass_kg > 0.0)) throw CliError("--mass: expected a positive mass in kg, got " + *mass);
  }
  std::tie(s.sieve_lower_m, s.sieve_upper_m) = parse_grading_m(grading);
  if (!(s.density_kg_m3 >= 1.0 && s.density_kg_m3 <= 1e5))
    throw CliError("--density: expected 1 to 100000 kg/m^3, got " + io::exact_decimal(s.density_kg_m3));
  if (mass && s.mass_kg > generate::max_mass_kg(s))
    throw CliError("--mass: expected at most " + io::exact_decimal(generate::max_mass_kg(s)) + " kg, what " +
                   std::to_string(generate::kMaxRocks) + " rocks (the cap on a set, as for --count) of the upper sieve size " +
                   "weigh at this density; got " + *mass);
  try {
    s.form = generate::parse_form_spec(form);
  } catch (const std::invalid_argument& e) {
    throw CliError(std::string("--form: ") + e.what());
  }
  if (!(s.hard_core_ratio >= 0.0 && s.hard_core_ratio <= generate::kMaxHardCoreRatio))
    throw CliError(
        "--hard-core: expected a ratio of the minimum nucleus distance to the mean spacing from 0 to 0.85, got " +
        io::exact_decimal(s.hard_core_ratio));
  if (!(s.chips.mean_count >= 0.0 && s.chips.mean_count <= generate::kMaxChipMeanCount))
    throw CliError("--chips: expected a mean number of chips per rock from 0 to " +
                   io::exact_decimal(generate::kMaxChipMeanCount) + ", got " + io::exact_decimal(s.chips.mean_count));
  if (!(s.chips.count_spread >= 0.0 && s.chips.count_spread <= 1.0))
    throw CliError("--chip-spread: expected 0 to 1, got " + io::exact_decimal(s.chips.count_spread));
  if (chip_depth) std::tie(s.chips.depth_lo, s.chips.depth_hi) = parse_chip_depth(*chip_depth);
  match_options.max_evaluations = static_cast<int>(match_evaluations);
  if (!(match_options.filter.min_face_area_fraction >= 0.0 && match_options.filter.min_face_area_fraction < 1.0))
    throw CliError("--min-face-fraction: expected a fraction of the surface from 0 to below 1, got " +
                   io::exact_decimal(match_options.filter.min_face_area_fraction));
  if (!(match_options.filter.min_edge_length_ratio >= 0.0 && match_options.filter.min_edge_length_ratio < 1.0))
    throw CliError("--min-edge-ratio: expected a fraction of r_eq from 0 to below 1, got " +
                   io::exact_decimal(match_options.filter.min_edge_length_ratio));
  if (out_dir.empty()) throw CliError("--out DIR is required");
  io::OutputSet outputs(out_dir);  // an existing file as --out: refused before the match search
  const auto final_set_path = std::filesystem::path(out_dir) / "rocks.shapes.json";
  if (match) {
    std::error_code ec;
    if (std::filesystem::equivalent(*match, final_set_path, ec))
      throw CliError("--match " + *match + " is the set this run would write (" + final_set_path.string() +
                     "); choose another --out");
    outputs.protect({*match});
  }
  nlohmann::json match_record;
  if (match) {
    std::vector<ConvexPolyhedron> target;
    try {
      for (auto& e : io::read_shapes_any(*match).shapes) target.push_back(std::move(e.shape));
    } catch (const std::exception& e) {
      throw CliError(std::string("--match: ") + e.what());
    }
    if (target.empty()) throw CliError("--match: " + *match + " holds no shapes");
    generate::MatchResult m;
    try {
      m = generate::match_settings(target, s, match_options);
    } catch (const std::invalid_argument& e) {
      throw CliError(std::string("--") + e.what());
    }
    std::printf("matched %s (%zu rocks) in %d evaluations of %d rocks; counts after the filter: %s\n",
                match->c_str(), target.size(), m.evaluations, match_options.rocks_per_evaluation,
                match_options.filter.text().c_str());
    std::printf("Kolmogorov-Smirnov distance per statistic (search sample; check: %d other rocks, another seed):\n",
                match_options.check_rocks);
    print_distance_table(m);
    auto describe = [](const generate::GeneratorSettings& g) {
      const generate::FormDistribution& d = g.form.kind == generate::FormSpec::Kind::flat        ? g.form.flat
                                            : g.form.kind == generate::FormSpec::Kind::elongated ? g.form.elongated
                                                                                                 : g.form.equant;
      char buf[400];
      std::snprintf(buf, sizeof buf,
                    "hard-core ratio %.4f, I/L %.4f..%.4f, S/I %.4f..%.4f, chips %.3f per rock (spread %.3f), "
                    "chip depth %.4f..%.4f r_eq",
                    g.hard_core_ratio, d.elongation.lo, d.elongation.hi, d.flatness.lo, d.flatness.hi,
                    g.chips.mean_count, g.chips.count_spread, g.chips.depth_lo, g.chips.depth_hi);
      return std::string(buf);
    };
    std::printf("settings found: %s\n  (were %s)\n", describe(m.settings).c_str(), describe(s).c_str());
    const long count_wanted = s.count;
    const double mass_wanted = s.mass_kg;
    s = m.settings;
    s.count = count_wanted, s.mass_kg = mass_wanted;
    match_record = m.to_json();
    match_record["target"] = *match;
    match_record["target_rocks"] = target.size();
  }

  generate::GeneratorReport report;
  std::vector<generate::GeneratedRock> rocks;
  try {
    rocks = generate::generate_rocks(s, &report);
  } catch (const std::invalid_argument& e) {
    throw CliError(e.what());
  }
  io::ShapeSet set = generate::make_shape_set(rocks, s, report);
  if (match) {
    set.provenance["match"] = match_record;
    // The class keeps its name, but its ranges are the fitted ones, not the documented defaults.
    set.provenance["generator"]["form"]["fitted_by_match"] = true;
  }
  const std::string set_path = final_set_path.string();
  io::write_shape_set(set, outputs.path("rocks.shapes.json"));
  if (write_off)
    for (const auto& e : set.shapes) io::write_off(e.shape, outputs.path("off/" + e.name + ".off"));
  outputs.commit();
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
    "                        [--hard-core R] [--chips MEAN] [--chip-spread W] [--chip-depth LO/HI]\n"
    "                        [--density KG_M3] [--off]\n"
    "                        [--match SET [--min-face-fraction F] [--min-edge-ratio R] [--match-evaluations N]]\n\n"
    "Each rock is one cell of a periodic Voronoi tessellation of nuclei placed with a minimum distance\n"
    "(random sequential addition). The cell is scaled along its principal axes for form, rotated by a\n"
    "uniformly distributed random rotation, optionally chipped at its corners, and scaled so that its sieve\n"
    "size (the intermediate extent of its minimal-width box) is uniform in the grading interval: every rock\n"
    "passes the upper sieve and is retained on the lower. Cells with fewer than 8 vertices or S/L < 0.15 are\n"
    "rejected and counted.\n\n"
    "  --count N         number of rocks (1 to 10000000); or\n"
    "  --mass KG         total mass (the last rock crosses it), at most what 10000000 rocks of the upper\n"
    "                    sieve size weigh (10^7 x density x upper^3)\n"
    "  --grading D/D     sieve interval in mm (default 22/32)\n"
    "  --form F          equant (I/L, S/I ~ U(0.7,1)), flat (S/I ~ U(0.4,0.6)), elongated (I/L ~ U(0.4,0.6)),\n"
    "                    or mixed:RATIO (each rock flat with probability RATIO, else equant). Default equant.\n"
    "  --hard-core R     minimum nucleus distance / mean spacing, 0 to 0.85 (0: Poisson-Voronoi). Default 0.6\n"
    "  --chips MEAN      corner chipping, MEAN chips per rock on average, 0 to 60 (default 0: none). A chip is\n"
    "                    a blow from a uniformly random direction u: the plane perpendicular to u, at the chip\n"
    "                    depth below the rock's farthest point along u, cuts off that corner (a corner of three\n"
    "                    faces gives one face and two vertices more). The count is Poisson per rock.\n"
    "  --chip-spread W   0 to 1 (default 0): each rock's Poisson mean is uniform in MEAN*(1-W)..MEAN*(1+W)\n"
    "  --chip-depth LO/HI  chip depth ~ U(LO, HI) times the rock's r_eq, 0 < LO <= HI < 1 (default 0.05/0.2)\n"
    "  --density KG_M3   for masses (default 2700; 1 to 100000)\n"
    "  --seed S          mt19937_64 seed (default 1; 0 to 2^64-1); the same seed gives byte-identical files\n"
    "  --out DIR         writes DIR/rocks.shapes.json (provenance: every setting and the rejection counts;\n"
    "                    attributes per rock: form, imposed ratios, sieve_size_m, mass_kg, chips when chipping);\n"
    "                    DIR appears complete or not at all\n"
    "  --off             also writes DIR/off/<rock>.off\n"
    "  --match SET       first search the hard-core ratio, the form class's I/L and S/I ranges (centres and\n"
    "                    widths), the chip count, spread and depth so that the rocks match SET on face and vertex\n"
    "                    counts, face-area fractions, face and dihedral angles, elongation and flatness\n"
    "                    (Kolmogorov-Smirnov distances, summed; fixed seed; the search starts from the other\n"
    "                    options); prints and records the distances before and after, on the search sample and\n"
    "                    on an independent check sample, and the settings found, then generates with them.\n"
    "                    Needs a single --form class.\n"
    "  --min-face-fraction F  for --match: faces below F of the rock's surface are not counted, in both sets\n"
    "                    (default 0.01)\n"
    "  --min-edge-ratio R     for --match: edges shorter than R r_eq are contracted before counting vertices,\n"
    "                    in both sets (default 0.05)\n"
    "  --match-evaluations N  for --match: the search's budget of evaluations of 300 rocks each (default 400:\n"
    "                    64 Halton points over the whole search box, then compass searches from the 3 best)\n",
    run,
    {"off"}};

}  // namespace ballast::cli
