// `ballast hummel`: the Hummel compression test from a shape set to force–displacement and PSD.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <optional>
#include <sstream>

#include "../commands.h"
#include "ballast/output/hummel_output.h"
#include "ballast/output/series_output.h"
#include "ballast/shape/generate/generator.h"
#include "ballast/shape/io/shape_set.h"
#include "ballast/shape/io/output_set.h"
#include "ballast/sim/scenarios/hummel.h"
#include "ballast/sim/scenarios/hummel_series.h"

namespace ballast::cli {
namespace {

// "30kN,60kN" or "30000N" -> newtons. A force needs its unit: a bare number is refused (30 could mean
// 30 N or 30 kN).

// "1,2,3" -> seeds.
std::vector<std::uint64_t> parse_seeds(const std::string& text) {
  std::vector<std::uint64_t> out;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) {
    const double v = parse_number(item, "--seeds");
    if (!(v >= 0.0 && v == std::floor(v) && v < 9e15)) throw CliError("--seeds: expected non-negative integers like 1,2,3, got '" + item + "'");
    const auto seed = static_cast<std::uint64_t>(v);
    if (std::find(out.begin(), out.end(), seed) != out.end()) throw CliError("--seeds: seed " + item + " is given twice");
    out.push_back(seed);
  }
  if (out.empty()) throw CliError("--seeds: expected a list of seeds like 1,2,3");
  return out;
}

struct Source {
  std::optional<std::string> shapes, pack_file;
  bool settle = false;  // the pack is a trimmed deposit (calibrate's packs/deposit_*): settle it first
  long count = 150;
};

// Fills (or reads) the pack for one seed into DIR and loads it to every peak force.
// `dir` is where the files go (inside the output set's staging folder), `shown` the folder the user
// will find them in.
sim::HummelRun fill_and_load(const Source& src, sim::HummelSettings s, std::uint64_t seed, const std::string& dir,
                             const std::string& shown, bool in_series, bool vtk, io::ShapeSet* pack_out) {
  s.seed = seed;
  nlohmann::json fill;
  io::ShapeSet pack;
  if (src.pack_file) {
    pack = io::read_shapes_any(*src.pack_file);
    fill = {{"pack_file", *src.pack_file}, {"rocks_in_sample", pack.shapes.size()}};
    if (src.settle) {
      sim::HummelPack settled = sim::settle_hummel(pack, s);
      pack = std::move(settled.pack);
      for (const auto& [key, v] : settled.filling.items()) fill[key] = v;
      fill["pack_files"] = {"pack.shapes.json", "pack.txt"};
      output::write_hummel_pack(dir, pack);
      std::printf("%s: settled the deposit's %d rocks with the run's materials (%.1f s); pack in %s/pack.shapes.json\n",
                  shown.c_str(), fill["rocks_in_sample"].get<int>(), fill["settle_wall_s"].get<double>(), shown.c_str());
    }
  } else {
    std::vector<ConvexPolyhedron> rocks;
    if (src.shapes) {
      for (auto& e : io::read_shapes_any(*src.shapes).shapes) rocks.push_back(std::move(e.shape));
    } else {
      generate::GeneratorSettings g;
      g.count = src.count;
      g.seed = seed;
      for (auto& r : generate::generate_rocks(g)) rocks.push_back(std::move(r.shape));
    }
    sim::HummelPack filled = sim::fill_hummel(rocks, s);
    pack = std::move(filled.pack);
    fill = std::move(filled.filling);
    fill["shapes"] = src.shapes ? *src.shapes : "generated 22/32 mm equant rocks, seed " + std::to_string(seed);
    fill["pack_files"] = {"pack.shapes.json", "pack.txt"};
    output::write_hummel_pack(dir, pack);
    std::printf("%s: filled %d rocks in %d rounds (%.1f s); pack in %s/pack.shapes.json\n", shown.c_str(),
                fill["rocks_in_sample"].get<int>(), fill["rounds"].get<int>(), fill["wall_s"].get<double>(), shown.c_str());
  }
  sim::HummelRun run;
  run.dir = dir;
  run.seed = seed;
  run.plate_speed_m_s = s.plate_speed_m_s;
  run.label = "seed " + std::to_string(seed);
  output::HummelRecorder recorder(dir, s.peak_forces_N, vtk);
  run.result = sim::run_hummel(pack, s, {&recorder});
  const nlohmann::json summary = output::write_hummel_outputs(dir, s, fill, run.result, &recorder);
  namespace k = output::hummel_keys;
  for (const auto& r : summary[k::series])
    std::printf("%speak %.1f kN: reached %.1f kN, max displacement %.2f mm, permanent %.2f mm, %d breaks (%.1f s)\n",
                in_series ? "  " : "", 1e-3 * r[k::peak_target_N].get<double>(), 1e-3 * r[k::peak_N].get<double>(),
                1e3 * r[k::max_displacement_m].get<double>(), 1e3 * r[k::permanent_displacement_m].get<double>(),
                r[k::breaks].get<int>(), r[k::wall_s].get<double>());
  std::fflush(stdout);
  if (pack_out) *pack_out = std::move(pack);
  return run;
}

int run(Args& args) {
  sim::HummelSettings s;
  const auto config = args.value("config");
  Source src;
  src.shapes = args.value("shapes");
  src.pack_file = args.value("pack");
  src.settle = args.flag("settle");
  const auto peaks = args.value("peak-force");
  const std::string out = args.value_or("out", "");
  const bool seed_given = args.value("seed").has_value();
  const std::uint64_t seed = args.seed("seed", 0);
  const auto seeds_text = args.value("seeds");
  src.count = args.integer("count", 150);
  const auto speed = args.value("speed");
  const bool speed_check = args.flag("speed-check");
  const bool no_crush = args.flag("no-crush");
  const bool vtk = !args.flag("no-vtk");
  args.finish();
  if (!args.positionals().empty()) throw CliError("unexpected argument '" + args.positionals()[0] + "' (see --help)");
  if (out.empty()) throw CliError("--out DIR is required");
  // Checked before the fill (an existing file is exit 2); every output of the run or the series is
  // staged and appears together at the end, or not at all.
  io::OutputSet outputs(out);
  const std::string stage = outputs.stage();
  for (const auto& in : {config, src.shapes, src.pack_file})
    if (in) outputs.protect({*in});
  if (src.count < 1 || src.count > 100000) throw CliError("--count: expected a number of rocks from 1 to 100000");
  if (src.shapes && src.pack_file) throw CliError("give --shapes (to fill the tube) or --pack (an already filled pack), not both");
  if (src.settle && !src.pack_file) throw CliError("--settle settles a deposit given by --pack (a calibration's packs/deposit_*.shapes.json)");
  if (config) sim::read_hummel_config(*config, s);
  std::vector<std::uint64_t> seeds{seed_given ? seed : s.seed};
  if (seeds_text) {
    if (seed_given) throw CliError("give --seed (one pack) or --seeds (a series), not both");
    if (src.pack_file) throw CliError("--seeds fills one pack per seed; it cannot be used with --pack");
    seeds = parse_seeds(*seeds_text);
  }
  if (speed_check && seeds.size() < 2)
    throw CliError("--speed-check compares with the scatter between packing seeds: give --seeds with at least two");
  if (peaks) s.peak_forces_N = parse_forces(*peaks, "--peak-force");
  if (speed) s.plate_speed_m_s = parse_number(*speed, "--speed");
  if (no_crush) s.mechanisms.crushing = false;
  s.seed = seeds.front();
  sim::validate(s);
  if (seeds.size() == 1) {
    fill_and_load(src, s, seeds.front(), stage, out, false, vtk, nullptr);
    outputs.commit();
    std::printf("report: %s/report.html\n", out.c_str());
    return 0;
  }
  std::vector<sim::HummelRun> runs;
  io::ShapeSet first_pack;
  for (std::uint64_t k : seeds) {
    std::printf("seed %llu:\n", static_cast<unsigned long long>(k));
    const std::string sub = "/seed_" + std::to_string(k);
    runs.push_back(fill_and_load(src, s, k, stage + sub, out + sub, true, vtk, runs.empty() ? &first_pack : nullptr));
    runs.back().dir = "seed_" + std::to_string(k);
  }
  std::optional<sim::HummelRun> check;
  if (speed_check) {
    sim::HummelSettings half = s;
    half.plate_speed_m_s = 0.5 * s.plate_speed_m_s;
    half.seed = seeds.front();
    const std::string sub = "seed_" + std::to_string(seeds.front()) + "_half_speed";
    std::printf("seed %llu at half speed (%g m/s):\n", static_cast<unsigned long long>(seeds.front()), half.plate_speed_m_s);
    check = sim::HummelRun{};
    output::HummelRecorder recorder(stage + "/" + sub, half.peak_forces_N, vtk);
    check->result = sim::run_hummel(first_pack, half, {&recorder});
    output::write_hummel_outputs(stage + "/" + sub, half, {{"pack_file", runs.front().dir + "/pack.shapes.json"}}, check->result, &recorder);
    check->dir = sub;
    check->seed = seeds.front();
    check->plate_speed_m_s = half.plate_speed_m_s;
    check->label = "seed " + std::to_string(seeds.front()) + " at half speed";
  }
  const sim::CurveComparison cmp;
  const nlohmann::json comparison = sim::compare_hummel_series(runs, check ? &*check : nullptr, s, cmp);
  const nlohmann::json sum = output::write_hummel_series(stage, runs, check ? &*check : nullptr, s, cmp, comparison);
  outputs.commit();
  for (const auto& p : sum["peaks"]) {
    std::printf("peak %.1f kN over %zu seeds: max displacement %.2f +- %.2f mm, permanent %.2f +- %.2f mm, breaks %.1f +- %.1f;"
                " RMS force difference between seeds %.2f kN",
                1e-3 * p["peak_force_target_N"].get<double>(), seeds.size(),
                1e3 * p["max_displacement_from_seating_m"]["mean"].get<double>(), 1e3 * p["max_displacement_from_seating_m"]["sd"].get<double>(),
                1e3 * p["permanent_displacement_from_seating_m"]["mean"].get<double>(),
                1e3 * p["permanent_displacement_from_seating_m"]["sd"].get<double>(), p["breaks"]["mean"].get<double>(),
                p["breaks"]["sd"].get<double>(), 1e-3 * p["rms_force_difference_between_seeds_N"]["rms_over_pairs"].get<double>());
    if (p.contains("speed_check"))
      std::printf("; half speed differs by %.2f kN: %s", 1e-3 * p["speed_check"]["rms_force_difference_N"].get<double>(),
                  p["speed_check"]["quasi_static"].get<bool>() ? "quasi-static" : "NOT quasi-static");
    std::printf("\n");
  }
  std::printf("report: %s/report.html\n", out.c_str());
  return 0;
}

}  // namespace

const Command kHummel{
    "hummel", "the Hummel compression test: fill the tube, load to peak forces, force-displacement and PSD",
    "usage: ballast hummel --out DIR [--shapes SET | --pack PACK] [--peak-force 30kN,60kN] [--config FILE] [options]\n"
    "\n"
    "Fills a decagonal steel tube (corners on a 150 mm circle) with rocks by gravitational deposition in\n"
    "rounds, removes every rock whose centroid is above 150 mm, settles, saves the pack, then for each\n"
    "peak force loads it with a decagonal plate at constant speed until the plate force reaches the\n"
    "peak, reverses, and stops when the force is back to zero. Crushing is on (f_t = f0 / r_eq).\n"
    "  --shapes SET        rocks to fill with (cycled, each randomly rotated); default: generated 22/32 mm\n"
    "  --count N           rocks generated when no --shapes is given (150)\n"
    "  --pack PACK         load an already filled pack (DIR/pack.shapes.json of an earlier run)\n"
    "  --settle            with --pack: the pack is a trimmed deposit (a calibration's\n"
    "                      packs/deposit_<seed>_*.shapes.json); settle it with the run's materials first,\n"
    "                      as the filling does and as each calibration run does\n"
    "  --peak-force LIST   peak forces with their unit, e.g. 30kN,60kN (30kN, the Yade peer script's Fmax)\n"
    "  --speed V           plate speed, m/s (0.2)\n"
    "  --seed S            rocks generated, their order and rotations (1)\n"
    "  --seeds LIST        a series over packing seeds, e.g. 1,2,3: one pack per seed in DIR/seed_<S>/,\n"
    "                      and DIR/report.html and DIR/summary.json with the spread between seeds\n"
    "  --speed-check       with --seeds: also load the first seed's pack at half the plate speed and\n"
    "                      show whether that changes the curve less than the scatter between seeds\n"
    "  --no-crush          rocks never break\n"
    "  --no-vtk            skip the VTK frames\n"
    "  --config FILE       a TOML file with a [hummel] table of settings: device, filling, press program\n"
    "                      (hold_s, cycles, frame_stiffness_N_m), materials and pair laws, and every\n"
    "                      mechanism key (crush_criterion, normal_law, ...); docs/config.md lists them\n"
    "Writes DIR/pack.shapes.json, DIR/pack.txt (Yade textPolyhedra), DIR/report.html, DIR/summary.json and\n"
    "per peak DIR/peak_<F>kN/{force_displacement.csv, psd.csv, events.csv, summary.json, vtk/}.\n"
    "Exit code 2: bad input, or a peak the sample cannot reach; 1: the run failed.\n",
    run,
    {"no-crush", "no-vtk", "speed-check", "settle"}};

}  // namespace ballast::cli
