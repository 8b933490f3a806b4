// `ballast crush-test --out DIR`: the single-rock crush test (sim/src/scenarios/crush_test.cpp).
#include <cstdio>

#include "../commands.h"
#include "ballast/shape/generate/generator.h"
#include "ballast/shape/io/shape_set.h"
#include "ballast/sim/scenarios/crush_test.h"
#include "ballast/sim/sim_error.h"

namespace ballast::cli {
namespace {

int run(Args& args) {
  sim::CrushTestSettings s;
  const std::string out = args.value_or("out", "");
  const auto shapes = args.value("shapes");
  const long index = args.integer("index", 0);
  const long seed = args.integer("seed", 1);
  s.plate_speed_m_s = args.number("speed", s.plate_speed_m_s);
  s.max_displacement_m = 1e-3 * args.number("max-displacement", 1e3 * s.max_displacement_m);
  s.max_force_N = 1e3 * args.number("max-force", 0.0);
  s.hold_s = args.number("hold", 0.0);
  s.crush.f0_Pa_m = args.number("f0", s.crush.f0_Pa_m);
  s.crush.min_r_eq_m = 1e-3 * args.number("min-size", 1e3 * s.crush.min_r_eq_m);
  const std::string criterion = args.value_or("criterion", "seed");
  s.rock.kv_N_m3 = args.number("kv", s.rock.kv_N_m3);
  s.steel.kv_N_m3 = s.rock.kv_N_m3;
  s.damping = args.number("damping", s.damping);
  s.crush.seed = static_cast<std::uint64_t>(std::max(0L, seed));
  s.plot = !args.flag("no-plot");
  args.finish();
  if (!args.positionals().empty()) throw CliError("unexpected argument '" + args.positionals()[0] + "' (see --help)");
  if (out.empty()) throw CliError("--out DIR is required");
  if (seed < 0) throw CliError("--seed: expected a non-negative integer");
  if (criterion == "seed")
    s.crush.criterion = sim::CrushCriterion::seed;
  else if (criterion == "weibull")
    s.crush.criterion = sim::CrushCriterion::weibull;
  else if (criterion == "mohr-coulomb")
    s.crush.criterion = sim::CrushCriterion::mohr_coulomb;
  else
    throw CliError("--criterion: expected seed, weibull or mohr-coulomb, got '" + criterion + "'");
  try {
    sim::validate(s);
  } catch (const sim::SimError& e) {
    throw CliError(e.what());
  }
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
  nlohmann::json sum;
  try {
    sum = sim::run_crush_test(rock, s, out);
  } catch (const sim::SimError& e) {
    throw std::runtime_error(e.what());
  }
  std::printf("%s: rock %s\n", out.c_str(), source.c_str());
  std::printf("peak force %.3f kN, %d breaks, %d fragments, %lld steps in %.2f s\n", 1e-3 * sum["peak_force_N"].get<double>(),
              sum["breaks"].get<int>(), sum["fragments_final"].get<int>(), sum["steps"].get<long long>(),
              sum["wall_s"].get<double>());
  return 0;
}

}  // namespace

const Command kCrushTest{
    "crush-test", "load one rock between a base and a plate until it breaks (seed Fig. 6)",
    "usage: ballast crush-test --out DIR [--shapes SET --index K | --seed S] [options]\n"
    "\n"
    "One rock on a fixed base is loaded by a plate moving down at constant speed to a displacement or\n"
    "a force, optionally held at that force, then unloaded until the plate leaves it. The rock breaks\n"
    "into four when its von Mises stress exceeds its strength (default f_t = f0 / r_eq).\n"
    "  --shapes SET --index K  the rock: shape K of a shape file (default: a generated 22/32 mm rock)\n"
    "  --seed S                seed of the generated rock and of Weibull strengths (1)\n"
    "  --speed V               plate speed, m/s (0.05)\n"
    "  --max-displacement MM   load to this plate travel, mm (default: 60 % of the rock's height)\n"
    "  --max-force KN          ... or to this force, kN (off)\n"
    "  --hold S                hold the max force for S seconds before unloading (needs --max-force)\n"
    "  --criterion C           seed | weibull | mohr-coulomb (seed)\n"
    "  --f0 F                  seed strength constant, Pa m (7.5e4 = Yade's 7.5e7 Pa mm)\n"
    "  --min-size MM           rocks with r_eq below this never split, mm (3)\n"
    "  --kv K                  normal volumetric stiffness of rock and steel, N/m^3 (1e12; pair 5e11)\n"
    "  --damping D             Cundall damping (0.8)\n"
    "  --no-plot               skip the SVG plot (needs gnuplot)\n"
    "Writes force_displacement.csv, events.csv, summary.json, force_displacement.svg, vtk/.\n",
    run,
    {"no-plot"}};

}  // namespace ballast::cli
