// `ballast crush-test --out DIR`: the single-rock crush test (sim/src/scenarios/crush_test.cpp).
#include <cstdio>
#include <memory>

#include "../commands.h"
#include "ballast/output/crush_output.h"
#include "ballast/output/vtk_frames.h"
#include "ballast/shape/generate/generator.h"
#include "ballast/shape/io/shape_set.h"
#include "ballast/shape/io/output_set.h"
#include "ballast/sim/scenarios/crush_test.h"

namespace ballast::cli {
namespace {

int run(Args& args) {
  sim::CrushTestSettings s;
  const std::string out = args.value_or("out", "");
  const auto config = args.value("config");
  const auto shapes = args.value("shapes");
  const bool index_given = args.value("index").has_value();
  const long index = args.integer("index", 0);
  const std::uint64_t seed = args.seed("seed", 1);
  const auto speed = args.value("speed");
  const auto max_displacement = args.value("max-displacement");
  const auto max_force = args.value("max-force");
  const auto hold = args.value("hold");
  const auto f0 = args.value("f0");
  const auto min_size = args.value("min-size");
  const auto criterion = args.value("criterion");
  const auto kv = args.value("kv");
  const auto damping = args.value("damping");
  const bool plot = !args.flag("no-plot");
  const bool vtk = !args.flag("no-vtk");
  args.finish();
  if (!args.positionals().empty()) throw CliError("unexpected argument '" + args.positionals()[0] + "' (see --help)");
  if (out.empty()) throw CliError("--out DIR is required");
  if (index_given && !shapes) throw CliError("--index picks a rock of --shapes SET; without --shapes the rock is generated");
  // Checked before any work (an existing file is exit 2); the outputs appear together at the end.
  io::OutputSet outputs(out);
  if (config) outputs.protect({*config});
  if (shapes) outputs.protect({*shapes});
  if (config) sim::read_crush_test_config(*config, s);
  // Options override the config.
  if (speed) s.plate_speed_m_s = parse_number(*speed, "--speed");
  if (max_displacement) s.max_displacement_m = 1e-3 * parse_number(*max_displacement, "--max-displacement");
  if (max_force) s.max_force_N = 1e3 * parse_number(*max_force, "--max-force");
  if (hold) s.hold_s = parse_number(*hold, "--hold");
  if (criterion) {
    const std::string c = *criterion;
    if (c != "seed" && c != "weibull" && c != "weibull-scatter" && c != "mohr-coulomb" && c != "size-effect")
      throw CliError("--criterion: expected seed, weibull, weibull-scatter, mohr-coulomb or size-effect, got '" + c + "'");
    s.mechanisms.crush_criterion = c;
  }
  if (f0) s.mechanisms.set("f0_Pa_m", parse_number(*f0, "--f0"));
  if (min_size) s.mechanisms.min_fragment_r_eq_m = 1e-3 * parse_number(*min_size, "--min-size");
  if (kv) {
    const double k = parse_number(*kv, "--kv");
    if (!(k > 0.0)) throw CliError("--kv: expected a positive stiffness in N/m^3, got " + *kv);
    s.rock.kv_N_m3 = s.steel.kv_N_m3 = k;
  }
  if (damping) s.damping = parse_number(*damping, "--damping");
  s.mechanisms.strength_seed = seed;
  sim::validate(s);
  ConvexPolyhedron rock;
  std::string source;
  if (shapes) {
    const auto set = io::read_shapes_any(*shapes);
    if (index < 0 || index >= static_cast<long>(set.shapes.size()))
      throw CliError("--index: expected 0.." + std::to_string(static_cast<long>(set.shapes.size()) - 1) + " for " +
                     *shapes + ", got " + std::to_string(index));
    rock = set.shapes[index].shape;
    source = *shapes + " #" + std::to_string(index) + " (" + set.shapes[index].name + ")";
  } else {
    generate::GeneratorSettings g;
    g.count = 1;
    g.seed = static_cast<std::uint64_t>(seed);
    rock = generate::generate_rocks(g).front().shape;
    source = "generated: 22/32 mm equant Voronoi rock, seed " + std::to_string(seed);
  }
  std::unique_ptr<output::VtkFrames> frames;
  sim::Observers observers;
  if (vtk) {
    frames = std::make_unique<output::VtkFrames>(outputs.stage() + "/vtk", 0);
    observers.push_back(frames.get());
  }
  const sim::CrushTestResult r = sim::run_crush_test(rock, s, observers);
  output::write_crush_test_outputs(outputs.stage(), s, r, source, plot);
  outputs.commit();
  std::printf("%s: rock %s\n", out.c_str(), source.c_str());
  std::printf("peak force %.3f kN, %d breaks, %d fragments, %lld steps in %.2f s\n", 1e-3 * r.test.peak_force_N,
              static_cast<int>(r.test.breaks.size()), r.fragments_final, static_cast<long long>(r.test.steps), r.test.wall_s);
  return 0;
}

}  // namespace

const Command kCrushTest{
    "crush-test", "load one rock between a base and a plate until it breaks (seed Fig. 6)",
    "usage: ballast crush-test --out DIR [--shapes SET --index K | --seed S] [--config FILE] [options]\n"
    "\n"
    "One rock on a fixed base is loaded by a plate moving down at constant speed to a displacement or\n"
    "a force, optionally held at that force, then unloaded until the plate leaves it. The rock breaks\n"
    "into four when its von Mises stress exceeds its strength (default f_t = f0 / r_eq).\n"
    "  --shapes SET --index K  the rock: shape K of a shape file (default: a generated 22/32 mm rock)\n"
    "  --seed S                seed of the generated rock and of Weibull strengths (1)\n"
    "  --config FILE           a TOML file with a [crush_test] table (docs/config.md): every setting\n"
    "                          and mechanism key; the options below override it\n"
    "  --speed V               plate speed, m/s (0.05)\n"
    "  --max-displacement MM   load to this plate travel, mm (default: 60 % of the rock's height)\n"
    "  --max-force KN          ... or to this force, kN (off)\n"
    "  --hold S                hold the max force for S seconds before unloading (needs --max-force)\n"
    "  --criterion C           seed | weibull | weibull-scatter | mohr-coulomb | size-effect (seed)\n"
    "  --f0 F                  seed strength constant, Pa m (7.5e4 = Yade's 7.5e7 Pa mm)\n"
    "  --min-size MM           rocks with r_eq below this never split, mm (3)\n"
    "  --kv K                  normal volumetric stiffness of rock and steel, N/m^3 (1e12; pair 5e11)\n"
    "  --damping D             Cundall damping (0.8)\n"
    "  --no-plot               skip the SVG plot (needs gnuplot)\n"
    "  --no-vtk                skip the VTK frames\n"
    "Writes force_displacement.csv, events.csv, summary.json, force_displacement.svg, vtk/.\n",
    run,
    {"no-plot", "no-vtk"}};

}  // namespace ballast::cli
