// `ballast hummel`: the Hummel compression test from a shape set to force–displacement and PSD.
#include <toml++/toml.h>

#include <cstdio>
#include <filesystem>
#include <sstream>

#include "../commands.h"
#include "ballast/shape/generate/generator.h"
#include "ballast/shape/io/shape_set.h"
#include "ballast/sim/scenarios/hummel.h"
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

int run(Args& args) {
  sim::HummelSettings s;
  const auto config = args.value("config");
  const auto shapes = args.value("shapes");
  const auto pack_file = args.value("pack");
  const auto peaks = args.value("peak-force");
  const std::string out = args.value_or("out", "");
  const long seed = args.integer("seed", 1);
  const long count = args.integer("count", 150);
  const auto speed = args.value("speed");
  const bool no_crush = args.flag("no-crush");
  const bool no_vtk = args.flag("no-vtk");
  args.finish();
  if (!args.positionals().empty()) throw CliError("unexpected argument '" + args.positionals()[0] + "' (see --help)");
  if (out.empty()) throw CliError("--out DIR is required");
  if (seed < 0) throw CliError("--seed: expected a non-negative integer");
  if (count < 1) throw CliError("--count: expected a positive number of rocks");
  if (shapes && pack_file) throw CliError("give --shapes (to fill the tube) or --pack (an already filled pack), not both");
  if (config) apply_config(*config, s);
  if (peaks) s.peak_forces_N = parse_forces(*peaks);
  if (speed) s.plate_speed_m_s = parse_number(*speed, "--speed");
  if (no_crush) s.crushing = false;
  if (no_vtk) s.vtk = false;
  s.seed = static_cast<std::uint64_t>(seed);
  try {
    sim::validate(s);
  } catch (const sim::SimError& e) {
    throw CliError(e.what());
  }
  try {
    nlohmann::json fill;
    io::ShapeSet pack;
    if (pack_file) {
      pack = io::read_shapes_any(*pack_file);
      fill = {{"pack_file", *pack_file}, {"rocks_in_sample", pack.shapes.size()}};
    } else {
      std::vector<ConvexPolyhedron> rocks;
      if (shapes) {
        for (auto& e : io::read_shapes_any(*shapes).shapes) rocks.push_back(std::move(e.shape));
      } else {
        generate::GeneratorSettings g;
        g.count = count;
        g.seed = static_cast<std::uint64_t>(seed);
        for (auto& r : generate::generate_rocks(g)) rocks.push_back(std::move(r.shape));
      }
      try {
        pack = sim::fill_hummel(rocks, s, out, &fill);
      } catch (const sim::SimError& e) {
        if (std::string(e.what()).find("do not fit") != std::string::npos) throw CliError(e.what());
        throw;
      }
      fill["shapes"] = shapes ? *shapes : "generated 22/32 mm equant rocks, seed " + std::to_string(seed);
      std::printf("%s: filled %d rocks in %d rounds (%.1f s); pack in %s/pack.shapes.json\n", out.c_str(),
                  fill["rocks_in_sample"].get<int>(), fill["rounds"].get<int>(), fill["wall_s"].get<double>(), out.c_str());
    }
    const auto sum = sim::load_hummel(pack, s, out, fill);
    for (const auto& r : sum["series"])
      std::printf("peak %.1f kN: reached %.1f kN, max displacement %.2f mm, permanent %.2f mm, %d breaks (%.1f s)\n",
                  1e-3 * r["peak_force_target_N"].get<double>(), 1e-3 * r["peak_force_N"].get<double>(),
                  1e3 * r["max_displacement_m"].get<double>(), 1e3 * r["permanent_displacement_m"].get<double>(),
                  r["breaks"].get<int>(), r["wall_s"].get<double>());
    std::printf("report: %s/report.html\n", out.c_str());
  } catch (const sim::SimError& e) {
    const std::string m = e.what();
    if (m.find("cannot be reached") != std::string::npos) throw CliError(m);
    throw std::runtime_error(m);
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
    "  --speed V           plate speed, m/s (0.1)\n"
    "  --seed S            rock order and rotations (1)\n"
    "  --no-crush          rocks never break\n"
    "  --no-vtk            skip the VTK frames\n"
    "  --config FILE       a TOML file with a [hummel] table of settings (keys as in summary.json's\n"
    "                      settings, e.g. plate_speed_m_s, f0_Pa_m, rock_kv_N_m3, peak_forces_N)\n"
    "Writes DIR/pack.shapes.json, DIR/pack.txt (Yade textPolyhedra), DIR/report.html, DIR/summary.json and\n"
    "per peak DIR/peak_<F>kN/{force_displacement.csv, psd.csv, events.csv, summary.json, vtk/}.\n",
    run,
    {"no-crush", "no-vtk"}};

}  // namespace ballast::cli
