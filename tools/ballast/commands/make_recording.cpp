// `ballast make-recording --out FILE.csv`: a Hummel test of the project's own simulator written as a
// laboratory press writes it (docs/calibrate.md, "Recordings with a known answer"): its own packing
// seed, sensor noise, a sampling rate, the lab's units and delimiter, and beside it the answer key
// (FILE.truth.json: every setting and the seed). Calibrations are proven on such recordings.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <sstream>

#include "../commands.h"
#include "ballast/shape/generate/generator.h"
#include "ballast/shape/io/atomic_file.h"
#include "ballast/shape/io/shape_set.h"
#include "ballast/sim/calibrate/statistics.h"
#include "ballast/sim/scenarios/hummel.h"

namespace fs = std::filesystem;

namespace ballast::cli {
namespace {

double gaussian(sim::stats::SplitMix& rng) {  // Box–Muller, deterministic
  const double u1 = 1.0 - rng.uniform(), u2 = rng.uniform();
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * M_PI * u2);
}

std::string number_text(double v, bool comma) {
  char b[40];
  std::snprintf(b, sizeof b, "%.6g", v);
  std::string s = b;
  if (comma)
    for (char& c : s)
      if (c == '.') c = ',';
  return s;
}

int run(Args& args) {
  const std::string out = args.value_or("out", "");
  const auto config = args.value("config");
  const long seed = args.integer("seed", 101);
  const long count = args.integer("count", 150);
  const auto shapes = args.value("shapes");
  const auto peak_text = args.value("peak-force");
  const double force_noise_N = args.number("force-noise-N", 20.0);
  const double disp_noise_mm = args.number("displacement-noise-mm", 0.005);
  const long samples = args.integer("samples", 2000);
  const long noise_seed = args.integer("noise-seed", 1);
  const std::string units = args.value_or("units", "mm,kN");
  const std::string delim_name = args.value_or("delimiter", "semicolon");
  const auto psd_file = args.value("psd");
  args.finish();
  if (!args.positionals().empty()) throw CliError("unexpected argument '" + args.positionals()[0] + "' (see --help)");
  if (out.empty()) throw CliError("--out FILE.csv is required");
  if (fs::is_directory(out)) throw CliError("--out: '" + out + "' is a folder: expected the recording's file name");
  if (seed < 0) throw CliError("--seed: expected a non-negative integer");
  if (noise_seed < 0) throw CliError("--noise-seed: expected a non-negative integer");
  if (count < 1 || count > 100000) throw CliError("--count: expected a number of rocks from 1 to 100000");
  if (!(force_noise_N >= 0 && force_noise_N < 1e6)) throw CliError("--force-noise-N: expected a force noise sd from 0 to 1e6 N");
  if (!(disp_noise_mm >= 0 && disp_noise_mm < 10)) throw CliError("--displacement-noise-mm: expected a noise sd from 0 to 10 mm");
  if (samples < 20 || samples > 10000000) throw CliError("--samples: expected from 20 to 10^7 samples");
  double to_length = 0, to_force = 0;
  std::string length_unit, force_unit;
  if (units == "mm,kN") to_length = 1e3, to_force = 1e-3, length_unit = "mm", force_unit = "kN";
  else if (units == "m,N") to_length = 1.0, to_force = 1.0, length_unit = "m", force_unit = "N";
  else if (units == "mm,N") to_length = 1e3, to_force = 1.0, length_unit = "mm", force_unit = "N";
  else throw CliError("--units: expected mm,kN or m,N or mm,N, got '" + units + "'");
  char delim;
  if (delim_name == "semicolon") delim = ';';
  else if (delim_name == "comma") delim = ',';
  else if (delim_name == "tab") delim = '\t';
  else throw CliError("--delimiter: expected semicolon, comma or tab, got '" + delim_name + "'");
  const bool comma = delim == ';';  // as European lab software writes it

  sim::HummelSettings s;
  if (config) sim::read_hummel_config(*config, s);
  if (peak_text) s.peak_forces_N = parse_forces(*peak_text, "--peak-force");
  if (s.peak_forces_N.size() != 1) throw CliError("--peak-force: a recording has one peak force, like 30kN");
  s.seed = static_cast<std::uint64_t>(seed);
  sim::validate(s);

  std::vector<ConvexPolyhedron> rocks;
  if (shapes) {
    for (auto& e : io::read_shapes_any(*shapes).shapes) rocks.push_back(std::move(e.shape));
  } else {
    generate::GeneratorSettings g;
    g.count = count;
    g.seed = static_cast<std::uint64_t>(seed);
    for (auto& r : generate::generate_rocks(g)) rocks.push_back(std::move(r.shape));
  }
  const sim::HummelPack pack = sim::fill_hummel(rocks, s);
  const sim::HummelResult h = sim::run_hummel(pack.pack, s);
  const sim::HummelPeakResult& pk = h.peaks.front();
  const auto& c = pk.test.curve;
  if (c.size() < 2) throw CliError("the run recorded fewer than 2 samples");

  // Samples evenly in the laboratory's time (the press's sampling rate; the simulated press runs
  // plate_speed / lab_speed times faster), interpolated, with Gaussian sensor noise.
  sim::stats::SplitMix rng(static_cast<std::uint64_t>(noise_seed) * 0x9e3779b97f4a7c15ull + 17);
  const double t_end = c.back().lab_time_s, t_start = c.front().lab_time_s;
  std::ostringstream csv;
  csv << "# Hummel test made by ballast make-recording (a simulation written as a press writes it): seed " << seed
      << ", peak " << s.peak_forces_N.front() << " N, force noise sd " << force_noise_N << " N, displacement noise sd "
      << disp_noise_mm << " mm, " << samples << " samples; the answer key is beside it (.truth.json)\n";
  csv << "time [s]" << delim << "displacement [" << length_unit << "]" << delim << "force [" << force_unit << "]\n";
  // Besides the even samples, the press logs the point where its controller reverses (the peak
  // force): the simulated force can spike there for less than a sampling interval (a force chain
  // after a break), and a recording without it would fall short of its target.
  size_t peak = 0;
  for (size_t k = 1; k < c.size(); ++k)
    if (c[k].force_N > c[peak].force_N) peak = k;
  auto write = [&](double t, size_t j, double a) {
    const double d = c[j].crosshead_m + a * (c[j + 1].crosshead_m - c[j].crosshead_m) + 1e-3 * disp_noise_mm * gaussian(rng);
    const double f = c[j].force_N + a * (c[j + 1].force_N - c[j].force_N) + force_noise_N * gaussian(rng);
    csv << number_text(t, comma) << delim << number_text(d * to_length, comma) << delim << number_text(f * to_force, comma) << "\n";
  };
  size_t j = 0;
  bool peak_written = peak + 1 >= c.size();  // a curve ending at its peak has it as its last sample
  for (long i = 0; i < samples; ++i) {
    const double t = t_start + (t_end - t_start) * double(i) / double(samples - 1);
    if (!peak_written && t > c[peak].lab_time_s) {
      write(c[peak].lab_time_s, peak, 0.0);
      peak_written = true;
    }
    while (j + 2 < c.size() && c[j + 1].lab_time_s < t) ++j;
    const double span = c[j + 1].lab_time_s - c[j].lab_time_s;
    const double a = span > 0 ? std::clamp((t - c[j].lab_time_s) / span, 0.0, 1.0) : 0.0;
    if (t == c[peak].lab_time_s) peak_written = true;
    write(t, j, a);
  }
  nlohmann::json truth;
  truth["made_by"] = "ballast make-recording " BALLAST_VERSION;
  truth["recording"] = fs::path(out).filename().string();
  truth["packing_seed"] = seed;
  truth["rocks"] = shapes ? *shapes : "generated 22/32 mm equant rocks, count " + std::to_string(count) + ", seed " + std::to_string(seed);
  truth["force_noise_sd_N"] = force_noise_N;
  truth["displacement_noise_sd_mm"] = disp_noise_mm;
  truth["samples"] = samples;
  truth["samples_note"] = "evenly in the laboratory's time, and the peak force's sample besides (where the press reverses)";
  truth["lab_speed_m_s"] = s.lab_speed();
  truth["time_column"] = "laboratory seconds: simulated time x plate speed / lab_speed_m_s, segment by segment";
  truth["noise_seed"] = noise_seed;
  truth["settings"] = sim::to_json(s);
  truth["result"] = {{"peak_force_N", pk.test.peak_force_N},
                     {"max_crosshead_m", pk.test.max_crosshead_m},
                     {"final_crosshead_m", pk.test.final_crosshead_m},
                     {"breaks", pk.test.breaks.size()},
                     {"rocks_in_sample", pack.pack.shapes.size()}};
  const std::string truth_path = (fs::path(out).parent_path() / fs::path(out).stem()).string() + ".truth.json";
  if (!fs::path(out).parent_path().empty()) fs::create_directories(fs::path(out).parent_path());
  if (psd_file) {
    io::write_file_atomically(*psd_file, [&](std::ostream& o) {
      o << "# sieve analysis of the same test (ballast make-recording)\n";
      o << "sieve [mm],passing before [%],passing after [%]\n";
      for (size_t i = 0; i < pk.psd_before.sieve_mm.size(); ++i)
        o << pk.psd_before.sieve_mm[i] << "," << pk.psd_before.passing_percent[i] << "," << pk.psd_after.passing_percent[i] << "\n";
    });
  }
  io::write_file_atomically(truth_path, [&](std::ostream& o) { o << truth.dump(2) << "\n"; });
  io::write_file_atomically(out, [&](std::ostream& o) { o << csv.str(); });
  std::printf("wrote %s (%ld samples; peak %.2f kN, max displacement %.2f mm, %zu breaks) and %s\n", out.c_str(), samples,
              1e-3 * pk.test.peak_force_N, 1e3 * pk.test.max_crosshead_m, pk.test.breaks.size(), truth_path.c_str());
  return 0;
}

}  // namespace

const Command kMakeRecording{
    "make-recording", "a Hummel test of the simulator written as a lab's press writes it, with its answer key",
    "usage: ballast make-recording --out FILE.csv [--config FILE] [--peak-force 30kN] [--seed S] [options]\n"
    "\n"
    "Fills the Hummel tube with its own packing seed, loads it to the peak force and unloads (the\n"
    "[hummel] settings of --config, e.g. non-default rock_kv_N_m3, f0_Pa_m, rock_friction_deg), then\n"
    "writes the curve as a press would: samples evenly in time and the peak, where the press reverses,\n"
    "with Gaussian sensor noise, in the lab's units and delimiter. The time column is the laboratory's: the simulated press runs plate_speed_m_s,\n"
    "the laboratory's lab_speed_m_s ([hummel], unset: 2 mm/min). FILE.truth.json beside it is the answer\n"
    "key (every setting, seeds, noise).\n"
    "  --config FILE              a TOML file with a [hummel] table (docs/config.md)\n"
    "  --peak-force F             the peak, with its unit (30kN)\n"
    "  --seed S                   packing seed: rocks generated, order, rotations (101)\n"
    "  --count N | --shapes SET   rocks generated (150) or these rocks\n"
    "  --force-noise-N SD         force sensor noise sd (20 N)\n"
    "  --displacement-noise-mm SD displacement sensor noise sd (0.005 mm)\n"
    "  --samples N                samples evenly over the whole test (2000), the peak's besides\n"
    "  --noise-seed S             the noise's seed (1)\n"
    "  --units mm,kN|m,N|mm,N     columns' units (mm,kN)\n"
    "  --delimiter semicolon|comma|tab   (semicolon, with decimal commas)\n"
    "  --psd FILE                 also the sieve analysis before and after (CSV, % passing)\n",
    run,
    {}};

}  // namespace ballast::cli
