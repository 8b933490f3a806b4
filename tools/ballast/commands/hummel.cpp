// `ballast hummel`: the Hummel compression test from a shape set to force–displacement and PSD.
#include <toml++/toml.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <optional>
#include <filesystem>
#include <sstream>

#include "../commands.h"
#include "ballast/shape/generate/generator.h"
#include "ballast/shape/io/shape_set.h"
#include "ballast/sim/scenarios/hummel.h"
#include "ballast/sim/scenarios/hummel_series.h"
#include "ballast/sim/sim_error.h"

namespace ballast::cli {
namespace {

// "30kN,60kN" or "30000" (N) -> newtons.
std::vector<double> parse_forces(const std::string& text) {
  std::vector<double> out;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) {
    double scale = 1.0;
    std::string num = item;
    if (num.size() > 2 && (num.ends_with("kN") || num.ends_with("kn"))) {
      scale = 1e3;
      num.resize(num.size() - 2);
    } else if (num.size() > 1 && (num.ends_with("N") || num.ends_with("n"))) {
      num.resize(num.size() - 1);
    }
    const double v = parse_number(num, "--peak-force");
    if (!(v > 0.0)) throw CliError("--peak-force: expected positive forces like 30kN,60kN, got '" + item + "'");
    out.push_back(v * scale);
  }
  if (out.empty()) throw CliError("--peak-force: expected a list of forces like 30kN,60kN");
  return out;
}

// [hummel] keys of a config file; any other key is an error naming its line.
void apply_config(const std::string& path, sim::HummelSettings& s) {
  toml::table root;
  try {
    root = toml::parse_file(path);
  } catch (const toml::parse_error& e) {
    throw CliError(path + ":" + std::to_string(e.source().begin.line) + ": " + std::string(e.description()));
  }
  std::map<std::string, double*> numbers{
      {"tube_corner_radius_m", &s.tube_corner_radius_m}, {"tube_height_m", &s.tube_height_m},
      {"sample_height_m", &s.sample_height_m},           {"plate_clearance_m", &s.plate_clearance_m},
      {"plate_thickness_m", &s.plate_thickness_m},       {"fill_spacing_factor", &s.fill_spacing_factor},
      {"fill_height_m", &s.fill_height_m},               {"settle_kinetic_J", &s.settle_kinetic_J},
      {"settle_max_s", &s.settle_max_s},                 {"deposit_damping", &s.deposit_damping},
      {"deposit_friction_deg", &s.deposit_friction_deg}, {"deposit_kv_N_m3", &s.deposit_kv_N_m3},
      {"plate_speed_m_s", &s.plate_speed_m_s},           {"load_damping", &s.load_damping},
      {"f0_Pa_m", &s.crush.f0_Pa_m},                     {"min_fragment_r_eq_m", &s.crush.min_r_eq_m},
      {"rock_kv_N_m3", &s.rock.kv_N_m3},                 {"rock_ks_N_m", &s.rock.ks_N_m},
      {"rock_friction_deg", &s.rock.friction_deg},       {"rock_density_kg_m3", &s.rock.density_kg_m3},
      {"steel_kv_N_m3", &s.steel.kv_N_m3},               {"steel_ks_N_m", &s.steel.ks_N_m},
      {"steel_friction_deg", &s.steel.friction_deg},     {"dt_safety", &s.dt_safety}};
  for (const auto& [section, node] : root) {
    const auto line = std::to_string(node.source().begin.line);
    if (section.str() != "hummel" || !node.is_table())
      throw CliError(path + ":" + line + ": " + std::string(section.str()) + ": unknown section (expected [hummel])");
    for (const auto& [key, v] : *node.as_table()) {
      const std::string k(key.str()), l = std::to_string(v.source().begin.line);
      if (auto it = numbers.find(k); it != numbers.end()) {
        if (!v.is_number()) throw CliError(path + ":" + l + ": hummel." + k + ": expected a number");
        *it->second = v.is_integer() ? static_cast<double>(v.as_integer()->get()) : v.as_floating_point()->get();
      } else if (k == "tube_segments" || k == "max_fill_rounds" || k == "record_every") {
        if (!v.is_integer()) throw CliError(path + ":" + l + ": hummel." + k + ": expected an integer");
        const int x = static_cast<int>(v.as_integer()->get());
        (k == "tube_segments" ? s.tube_segments : k == "max_fill_rounds" ? s.max_fill_rounds : s.record_every) = x;
      } else if (k == "crushing") {
        if (!v.is_boolean()) throw CliError(path + ":" + l + ": hummel.crushing: expected true or false");
        s.crushing = v.as_boolean()->get();
      } else if (k == "peak_forces_N") {
        const toml::array* a = v.as_array();
        if (!a || a->empty()) throw CliError(path + ":" + l + ": hummel.peak_forces_N: expected a list of forces in N");
        s.peak_forces_N.clear();
        for (const auto& e : *a) {
          if (!e.is_number()) throw CliError(path + ":" + l + ": hummel.peak_forces_N: expected numbers (N)");
          s.peak_forces_N.push_back(e.is_integer() ? static_cast<double>(e.as_integer()->get()) : e.as_floating_point()->get());
        }
      } else {
        throw CliError(path + ":" + l + ": hummel." + k + ": unknown key (see ballast hummel --help)");
      }
    }
  }
}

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
  long count = 150;
};

// Fills (or reads) the pack for one seed into DIR and loads it to every peak force.
sim::HummelRunRecord fill_and_load(const Source& src, sim::HummelSettings s, std::uint64_t seed, const std::string& dir,
                                   bool in_series, io::ShapeSet* pack_out) {
  s.seed = seed;
  nlohmann::json fill;
  io::ShapeSet pack;
  if (src.pack_file) {
    pack = io::read_shapes_any(*src.pack_file);
    fill = {{"pack_file", *src.pack_file}, {"rocks_in_sample", pack.shapes.size()}};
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
    try {
      pack = sim::fill_hummel(rocks, s, dir, &fill);
    } catch (const sim::SimError& e) {
      if (std::string(e.what()).find("do not fit") != std::string::npos) throw CliError(e.what());
      throw;
    }
    fill["shapes"] = src.shapes ? *src.shapes : "generated 22/32 mm equant rocks, seed " + std::to_string(seed);
    std::printf("%s: filled %d rocks in %d rounds (%.1f s); pack in %s/pack.shapes.json\n", dir.c_str(),
                fill["rocks_in_sample"].get<int>(), fill["rounds"].get<int>(), fill["wall_s"].get<double>(), dir.c_str());
  }
  sim::HummelRunRecord rec;
  rec.dir = dir;
  rec.seed = seed;
  rec.plate_speed_m_s = s.plate_speed_m_s;
  rec.label = "seed " + std::to_string(seed);
  try {
    rec.summary = sim::load_hummel(pack, s, dir, fill);
  } catch (const sim::SimError& e) {
    const std::string m = e.what();
    if (m.find("cannot be reached") != std::string::npos) throw CliError(m);
    throw;
  }
  for (const auto& r : rec.summary["series"])
    std::printf("%speak %.1f kN: reached %.1f kN, max displacement %.2f mm, permanent %.2f mm, %d breaks (%.1f s)\n",
                in_series ? "  " : "", 1e-3 * r["peak_force_target_N"].get<double>(), 1e-3 * r["peak_force_N"].get<double>(),
                1e3 * r["max_displacement_m"].get<double>(), 1e3 * r["permanent_displacement_m"].get<double>(),
                r["breaks"].get<int>(), r["wall_s"].get<double>());
  std::fflush(stdout);
  if (pack_out) *pack_out = std::move(pack);
  return rec;
}

int run(Args& args) {
  sim::HummelSettings s;
  const auto config = args.value("config");
  Source src;
  src.shapes = args.value("shapes");
  src.pack_file = args.value("pack");
  const auto peaks = args.value("peak-force");
  const std::string out = args.value_or("out", "");
  const auto seed_text = args.value("seed");
  const long seed = seed_text ? parse_integer(*seed_text, "--seed") : 1;
  const auto seeds_text = args.value("seeds");
  src.count = args.integer("count", 150);
  const auto speed = args.value("speed");
  const bool speed_check = args.flag("speed-check");
  const bool no_crush = args.flag("no-crush");
  const bool no_vtk = args.flag("no-vtk");
  args.finish();
  if (!args.positionals().empty()) throw CliError("unexpected argument '" + args.positionals()[0] + "' (see --help)");
  if (out.empty()) throw CliError("--out DIR is required");
  if (seed < 0) throw CliError("--seed: expected a non-negative integer");
  if (src.count < 1) throw CliError("--count: expected a positive number of rocks");
  if (src.shapes && src.pack_file) throw CliError("give --shapes (to fill the tube) or --pack (an already filled pack), not both");
  std::vector<std::uint64_t> seeds{static_cast<std::uint64_t>(seed)};
  if (seeds_text) {
    if (seed_text) throw CliError("give --seed (one pack) or --seeds (a series), not both");
    if (src.pack_file) throw CliError("--seeds fills one pack per seed; it cannot be used with --pack");
    seeds = parse_seeds(*seeds_text);
  }
  if (speed_check && seeds.size() < 2)
    throw CliError("--speed-check compares with the scatter between packing seeds: give --seeds with at least two");
  if (config) apply_config(*config, s);
  if (peaks) s.peak_forces_N = parse_forces(*peaks);
  if (speed) s.plate_speed_m_s = parse_number(*speed, "--speed");
  if (no_crush) s.crushing = false;
  if (no_vtk) s.vtk = false;
  s.seed = seeds.front();
  try {
    sim::validate(s);
  } catch (const sim::SimError& e) {
    throw CliError(e.what());
  }
  try {
    if (seeds.size() == 1) {
      fill_and_load(src, s, seeds.front(), out, false, nullptr);
      std::printf("report: %s/report.html\n", out.c_str());
      return 0;
    }
    std::vector<sim::HummelRunRecord> runs;
    io::ShapeSet first_pack;
    for (std::uint64_t k : seeds) {
      std::printf("seed %llu:\n", static_cast<unsigned long long>(k));
      runs.push_back(fill_and_load(src, s, k, out + "/seed_" + std::to_string(k), true, runs.empty() ? &first_pack : nullptr));
      runs.back().dir = "seed_" + std::to_string(k);
    }
    std::optional<sim::HummelRunRecord> check;
    if (speed_check) {
      sim::HummelSettings half = s;
      half.plate_speed_m_s = 0.5 * s.plate_speed_m_s;
      const std::string sub = "seed_" + std::to_string(seeds.front()) + "_half_speed";
      std::printf("seed %llu at half speed (%g m/s):\n", static_cast<unsigned long long>(seeds.front()), half.plate_speed_m_s);
      half.seed = seeds.front();
      check = sim::HummelRunRecord{};
      check->summary = sim::load_hummel(first_pack, half, out + "/" + sub, {{"pack_file", runs.front().dir + "/pack.shapes.json"}});
      check->dir = sub;
      check->seed = seeds.front();
      check->plate_speed_m_s = half.plate_speed_m_s;
      check->label = "seed " + std::to_string(seeds.front()) + " at half speed";
    }
    const nlohmann::json sum = sim::write_hummel_series(runs, check ? &*check : nullptr, s, out);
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
  } catch (const sim::SimError& e) {
    throw std::runtime_error(e.what());
  }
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
    "  --peak-force LIST   peak forces, e.g. 30kN,60kN (30kN, the Yade peer script's Fmax)\n"
    "  --speed V           plate speed, m/s (0.2)\n"
    "  --seed S            rocks generated, their order and rotations (1)\n"
    "  --seeds LIST        a series over packing seeds, e.g. 1,2,3: one pack per seed in DIR/seed_<S>/,\n"
    "                      and DIR/report.html and DIR/summary.json with the spread between seeds\n"
    "  --speed-check       with --seeds: also load the first seed's pack at half the plate speed and\n"
    "                      show whether that changes the curve less than the scatter between seeds\n"
    "  --no-crush          rocks never break\n"
    "  --no-vtk            skip the VTK frames\n"
    "  --config FILE       a TOML file with a [hummel] table of settings (keys as in summary.json's\n"
    "                      settings, e.g. plate_speed_m_s, f0_Pa_m, rock_kv_N_m3, peak_forces_N)\n"
    "Writes DIR/pack.shapes.json, DIR/pack.txt (Yade textPolyhedra), DIR/report.html, DIR/summary.json and\n"
    "per peak DIR/peak_<F>kN/{force_displacement.csv, psd.csv, events.csv, summary.json, vtk/}.\n",
    run,
    {"no-crush", "no-vtk", "speed-check"}};

}  // namespace ballast::cli
