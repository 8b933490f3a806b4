#include "ballast/sim/calibrate/problem.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <set>
#include <sstream>

#include "ballast/sim/calibrate/statistics.h"
#include "ballast/sim/config/checked_table.h"
#include "ballast/sim/fnv1a.h"
#include "ballast/sim/sim_error.h"

namespace ballast::sim {

double FreeParameter::value(double u) const {
  // Clamped: exp(log(max)) may round a hair above max, which the key's own range could refuse.
  const double v = log_scale ? std::exp(std::log(min) + u * (std::log(max) - std::log(min))) : min + u * (max - min);
  return std::clamp(v, min, max);
}

double FreeParameter::unit(double v) const {
  if (log_scale) return (std::log(v) - std::log(min)) / (std::log(max) - std::log(min));
  return (v - min) / (max - min);
}

std::vector<double> CalibrationProblem::peaks_N() const {
  std::vector<double> p;
  for (const auto& r : recordings)
    if (std::find(p.begin(), p.end(), r.peak_force_N) == p.end()) p.push_back(r.peak_force_N);
  std::sort(p.begin(), p.end());
  return p;
}

HummelSettings CalibrationProblem::settings_at(const std::vector<double>& values) const {
  HummelSettings s = settings;
  const config::Schema schema = hummel_schema(s);
  for (size_t i = 0; i < parameters.size(); ++i) schema.set(parameters[i].key, values.at(i));
  s.peak_forces_N = peaks_N();
  validate(s);
  return s;
}

std::vector<Feature> CalibrationProblem::features() const {
  std::vector<Feature> out;
  for (size_t r = 0; r < recordings.size(); ++r)
    for (Feature f : feature_list(recordings[r].spec)) {
      f.name = "r" + std::to_string(r + 1) + "." + f.name;
      out.push_back(f);
    }
  return out;
}

std::vector<std::string> CalibrationProblem::feature_names() const {
  std::vector<std::string> n;
  for (const auto& f : features()) n.push_back(f.name);
  return n;
}

std::size_t CalibrationProblem::feature_count() const { return features().size(); }

std::string CalibrationProblem::pack_fingerprint() const {
  HummelSettings s = settings;
  s.peak_forces_N = {1.0};
  nlohmann::json j = {{"settings", hummel_schema(s).echo()}, {"rock_count", rock_count}, {"shapes_file", shapes_file}};
  j["settings"].erase("lab_speed_m_s");  // the pack is filled before any clock matters
  j["stage"] = "deposit";                  // trimmed, before the last settling (each run settles it)
  return fnv1a_hex(j.dump());
}

std::string CalibrationProblem::fingerprint() const {
  nlohmann::json j;
  HummelSettings s = settings;
  j["scenario"] = scenario;
  j["settings"] = hummel_schema(s).echo();
  j["peaks_N"] = peaks_N();
  j["seeds"] = seeds;
  j["scatter_seeds"] = scatter_seeds;
  j["rock_count"] = rock_count;
  j["shapes_file"] = shapes_file;
  j["max_breaks_per_rock"] = max_breaks_per_rock;
  for (const auto& p : parameters) j["parameters"].push_back({p.key, p.min, p.max, p.log_scale});
  j["features"] = feature_names();
  j["packs"] = "each run settles its seed's deposit with its own materials";  // journals of settled packs differ
  return fnv1a_hex(j.dump());
}

void prepare_recording(RecordingInput& r, const FeatureSpec& spec, double psd_noise_percent) {
  r.spec = spec;
  std::vector<double> passing;
  if (r.recording.psd) {
    r.spec.sieves_mm = r.recording.psd->sieve_mm;
    passing = r.recording.psd->passing_after_percent;
  }
  const auto curve = curve_points(r.recording);
  try {
    r.features = curve_features(curve, r.peak_force_N, r.spec, passing);
  } catch (const InputError& e) {
    throw InputError(r.recording.path + ": " + e.what());
  }
  r.sensor_cov = sensor_covariance(curve, r.peak_force_N, r.spec, r.recording.force_noise_N,
                                   r.recording.displacement_noise_m, psd_noise_percent);
}

namespace {

std::vector<std::uint64_t> seed_list(config::CheckedTable& t, const std::string& key, std::vector<std::uint64_t> fallback,
                                     nlohmann::json& echo, bool allow_empty) {
  const toml::node* n = t.node(key);
  if (n) {
    const toml::array* a = n->as_array();
    if (!a || (a->empty() && !allow_empty)) t.fail(n, key, "expected a list of packing seeds like [1, 2]");
    fallback.clear();
    for (const auto& e : *a) {
      if (!e.is_integer() || e.as_integer()->get() < 0) t.fail(n, key, "expected non-negative integer seeds");
      const auto v = static_cast<std::uint64_t>(e.as_integer()->get());
      if (std::find(fallback.begin(), fallback.end(), v) != fallback.end()) t.fail(n, key, "seed " + std::to_string(v) + " is given twice");
      fallback.push_back(v);
    }
  }
  echo[key] = fallback;
  return fallback;
}

int stage_points(config::CheckedTable& t, const std::string& key, nlohmann::json& echo) {
  const std::int64_t v = t.integer(key, 0, echo, 0);
  if (v > 10000) t.fail(t.node(key), key, "expected at most 10000 points");
  return static_cast<int>(v);
}

}  // namespace

CalibrationProblem read_calibration(const std::string& path, const std::vector<std::string>& recording_paths) {
  CalibrationProblem p;
  p.config_path = path;
  const toml::table root = config::parse_toml_file(path);
  config::only_sections(root, {"calibration", "scenario", "recording", "parameter", "objective"}, path, "docs/calibrate.md");
  nlohmann::json& echo = p.config_echo;

  config::CheckedTable c(config::subtable(root, "calibration", path), path, "calibration");
  nlohmann::json& ce = echo["calibration"];
  p.scenario = c.text("scenario", "hummel", ce, {"hummel"});
  p.seeds = seed_list(c, "seeds", p.seeds, ce, false);
  p.scatter_seeds = seed_list(c, "scatter_seeds", p.scatter_seeds, ce, true);
  for (auto s : p.scatter_seeds)
    if (std::find(p.seeds.begin(), p.seeds.end(), s) != p.seeds.end())
      c.fail(c.node("scatter_seeds"), "scatter_seeds", "seed " + std::to_string(s) + " is also in seeds: expected other packs");
  if (p.seeds.size() + p.scatter_seeds.size() < 3)
    c.fail(c.node("scatter_seeds"), "scatter_seeds", "expected at least 3 packs in seeds and scatter_seeds together (the scatter between packs is measured from them)");
  p.rock_count = c.integer("rock_count", p.rock_count, ce, 1);
  if (p.rock_count > 100000) c.fail(c.node("rock_count"), "rock_count", "expected at most 100000 rocks");
  p.shapes_file = c.text("shapes", "", ce);
  p.pack_cache = c.text("pack_cache", "", ce);
  if (!p.pack_cache.empty() && p.pack_cache.front() != '/' && path.find('/') != std::string::npos)
    p.pack_cache = path.substr(0, path.find_last_of('/') + 1) + p.pack_cache;  // relative to the config
  p.design_points = stage_points(c, "design_points", ce);
  p.zoom_points = stage_points(c, "zoom_points", ce);
  p.posterior_points = stage_points(c, "posterior_points", ce);
  p.threads = static_cast<int>(c.integer("threads", 0, ce, 0));
  p.max_breaks_per_rock = c.number("max_breaks_per_rock", p.max_breaks_per_rock, ce);
  if (!(p.max_breaks_per_rock >= 0.0 && p.max_breaks_per_rock <= 1e6))
    c.fail(c.node("max_breaks_per_rock"), "max_breaks_per_rock", "expected a number of breaks per rock from 0 (no limit) to 1e6");
  c.finish("docs/calibrate.md");

  config::CheckedTable sc(config::subtable(root, "scenario", path), path, "scenario");
  hummel_schema(p.settings).read(sc);
  sc.finish();

  const auto params = config::tables_of(root, "parameter", path);
  if (params.empty()) throw InputError(path + ": expected at least one [[parameter]] (key, min, max, scale)");
  std::set<std::string> seen;
  const config::Schema schema = hummel_schema(p.settings);
  for (size_t i = 0; i < params.size(); ++i) {
    config::CheckedTable t(*params[i], path, "parameter[" + std::to_string(i + 1) + "]");
    nlohmann::json pe;
    FreeParameter fp;
    fp.key = t.required_text("key", pe);
    if (!schema.has(fp.key) || !schema.numeric(fp.key))
      t.fail(t.node("key"), "key", "'" + fp.key + "' is not a numeric key of the scenario's config (docs/config.md)");
    if (fp.key == "seed" || fp.key == "peak_forces_N") t.fail(t.node("key"), "key", "'" + fp.key + "' cannot be a free parameter");
    if (!seen.insert(fp.key).second) t.fail(t.node("key"), "key", "'" + fp.key + "' is given twice");
    if (!t.has("min") || !t.has("max")) t.fail(nullptr, "min", "expected both min and max");
    fp.min = t.number("min", 0.0, pe);
    fp.max = t.number("max", 0.0, pe);
    fp.log_scale = t.text("scale", "linear", pe, {"linear", "log"}) == "log";
    if (!(fp.max > fp.min)) t.fail(t.node("max"), "max", "expected max > min");
    // Every run shares its seed's deposit (pack_for_seed), made with the fixed settings: a key that
    // shapes the deposit cannot vary between runs.
    static const std::set<std::string> deposit_keys = {"deposit_friction_deg", "deposit_kv_N_m3", "deposit_damping",
                                                       "fill_spacing_factor",  "fill_height_m",   "max_fill_rounds",
                                                       "tube_corner_radius_m", "tube_segments",   "tube_height_m",
                                                       "sample_height_m",      "rock_density_kg_m3"};
    if (deposit_keys.count(fp.key))
      t.fail(t.node("key"), "key", "'" + fp.key + "' shapes the deposit every run of a seed shares; it cannot be a free parameter (set it in [scenario])");
    if ((fp.key == "rock_kv_N_m3" || fp.key == "steel_kv_N_m3") && fp.min < p.settings.deposit_kv_N_m3) {
      std::ostringstream cap;
      cap << p.settings.deposit_kv_N_m3;
      t.fail(t.node("min"), "min",
             "below deposit_kv_N_m3 (" + cap.str() +
                 " N/m^3) the deposit's stiffness would vary with the parameter; expected min >= it, or a lower deposit_kv_N_m3 in [scenario]");
    }
    if (fp.log_scale && !(fp.min > 0)) t.fail(t.node("min"), "min", "a log-scale parameter needs min > 0");
    // Both bounds must be settings the scenario accepts (set() checks the key's range).
    HummelSettings probe = p.settings;
    const config::Schema ps = hummel_schema(probe);
    try {
      ps.set(fp.key, fp.min);
      ps.set(fp.key, fp.max);
    } catch (const InputError& e) {
      t.fail(t.node("min"), "min", std::string("bounds outside the key's range: ") + e.what());
    }
    t.finish("docs/calibrate.md");
    echo["parameters"].push_back(pe);
    p.parameters.push_back(fp);
  }

  config::CheckedTable o(config::subtable(root, "objective", path), path, "objective");
  nlohmann::json& oe = echo["objective"];
  p.spec.seating_fraction = o.number("seating_fraction", 0.02, oe);
  if (!(p.spec.seating_fraction > 0 && p.spec.seating_fraction < 0.5))
    o.fail(o.node("seating_fraction"), "seating_fraction", "expected a fraction of the peak in (0, 0.5)");
  p.spec.load_levels = o.numbers("load_levels", {0.1, 0.3, 0.5, 0.7, 0.9}, oe, "fractions of the peak");
  p.spec.unload_levels = o.numbers("unload_levels", {0.5, 0.05}, oe, "fractions of the peak");
  for (double q : p.spec.load_levels)
    if (!(q > p.spec.seating_fraction && q < 1)) o.fail(o.node("load_levels"), "load_levels", "expected fractions between seating_fraction and 1");
  for (size_t i = 0; i < p.spec.unload_levels.size(); ++i) {
    const double q = p.spec.unload_levels[i];
    if (!(q > 0 && q < 1)) o.fail(o.node("unload_levels"), "unload_levels", "expected fractions in (0, 1)");
    if (i > 0 && !(q < p.spec.unload_levels[i - 1])) o.fail(o.node("unload_levels"), "unload_levels", "expected falling levels");
  }
  p.psd_noise_percent = o.positive("psd_noise_percent", 1.0, oe, "% passing");
  if (const toml::node* w = o.node("weights")) {
    const toml::table* wt = w->as_table();
    if (!wt) o.fail(w, "weights", "expected a table of phase = weight");
    const std::set<std::string> phases = {"loading_low", "loading_middle", "loading_high", "peak", "unloading", "permanent", "psd"};
    for (const auto& [k, v] : *wt) {
      const std::string key(k.str());
      const double x = v.value<double>().value_or(std::nan(""));
      if (!phases.count(key)) o.fail(w, "weights." + key, "unknown phase (loading_low, loading_middle, loading_high, peak, unloading, permanent, psd)");
      if (!(x >= 0 && x <= 100)) o.fail(w, "weights." + key, "expected a weight from 0 to 100");
      p.phase_weights[key] = x;
      oe["weights"][key] = x;
    }
  }
  o.finish("docs/calibrate.md");

  const auto recs = config::tables_of(root, "recording", path);
  std::vector<std::string> files = recording_paths;
  std::vector<const toml::table*> rec_tables(files.size(), nullptr);
  // A [[recording]] names its file; recordings given on the command line without a table use defaults.
  for (size_t i = 0; i < recs.size(); ++i) {
    config::CheckedTable t(*recs[i], path, "recording[" + std::to_string(i + 1) + "]");
    nlohmann::json dummy;
    const std::string f = t.required_text("file", dummy);
    bool matched = false;
    for (size_t k = 0; k < files.size(); ++k)
      if (files[k] == f || (files[k].size() > f.size() && files[k].compare(files[k].size() - f.size(), f.size(), f) == 0 &&
                            files[k][files[k].size() - f.size() - 1] == '/')) {
        rec_tables[k] = recs[i];
        matched = true;
      }
    if (!matched && recording_paths.empty()) {
      // Relative to the config's folder when the command line names no recordings.
      const auto slash = path.find_last_of('/');
      files.push_back(f.front() == '/' || slash == std::string::npos ? f : path.substr(0, slash + 1) + f);
      rec_tables.push_back(recs[i]);
    } else if (!matched) {
      t.fail(t.node("file"), "file", "'" + f + "' is not among the recordings on the command line");
    }
  }
  if (files.empty()) throw InputError(path + ": no recordings: give them on the command line or as [[recording]] file = ...");
  for (size_t k = 0; k < files.size(); ++k) {
    RecordingInput r;
    r.recording = read_recording(files[k]);
    r.peak_force_N = r.recording.peak_force_N;
    nlohmann::json re;
    re["file"] = files[k];
    if (rec_tables[k]) {
      config::CheckedTable t(*rec_tables[k], path, "recording[" + std::to_string(k + 1) + "]");
      nlohmann::json dummy;
      t.required_text("file", dummy);
      r.peak_force_N = t.positive("peak_force_N", r.recording.peak_force_N, re, "N");
      const std::string psd = t.text("psd", "", re);
      if (!psd.empty()) {
        const auto slash = path.find_last_of('/');
        r.recording.psd = read_recording_psd(psd.front() == '/' || slash == std::string::npos ? psd : path.substr(0, slash + 1) + psd);
      }
      t.finish("docs/calibrate.md");
    }
    if (r.peak_force_N > 1.05 * r.recording.peak_force_N || r.peak_force_N < 0.5 * r.recording.peak_force_N)
      throw InputError(files[k] + ": peak_force_N " + std::to_string(r.peak_force_N) + " N is far from the recorded peak " +
                       std::to_string(r.recording.peak_force_N) + " N: expected the press's target for this recording");
    prepare_recording(r, p.spec, p.psd_noise_percent);
    re["peak_force_N"] = r.peak_force_N;
    re["samples"] = r.recording.samples.size();
    re["force_noise_N"] = r.recording.force_noise_N;
    re["displacement_noise_m"] = r.recording.displacement_noise_m;
    echo["recordings"].push_back(re);
    p.recordings.push_back(std::move(r));
  }
  // The laboratory's crosshead speed, the clock of rate-dependent laws: as configured, else the median
  // of the recordings' loading speeds (time columns), else the default.
  nlohmann::json& le = echo["lab_speed"];
  if (p.settings.lab_speed_m_s) {
    le = {{"lab_speed_m_s", *p.settings.lab_speed_m_s}, {"from", "[scenario] lab_speed_m_s"}};
  } else {
    std::vector<double> speeds;
    for (const auto& r : p.recordings)
      if (const auto v = loading_speed_m_s(r.recording)) speeds.push_back(*v);
    if (!speeds.empty()) {
      p.settings.lab_speed_m_s = stats::median(speeds);
      le = {{"lab_speed_m_s", *p.settings.lab_speed_m_s},
            {"from", "the median of the recordings' loading speeds: displacement over time from the first sample to the peak"},
            {"per_recording_m_s", speeds}};
      // Every run loads at one clock: recordings at different speeds are each simulated at the median.
      const auto [lo, hi] = std::minmax_element(speeds.begin(), speeds.end());
      if (*hi > 1.1 * *lo) {
        char m[400];
        std::snprintf(m, sizeof m,
                      "the recordings were loaded at different crosshead speeds (%.3g to %.3g mm/min): every run uses their "
                      "median, %.3g mm/min, as the laboratory's clock, so a rate-dependent law (the viscoelastic normal law, "
                      "the diagnosis's rate_dependence) sees one speed for all of them; [scenario] lab_speed_m_s chooses it",
                      6e4 * *lo, 6e4 * *hi, 6e4 * *p.settings.lab_speed_m_s);
        p.notices.emplace_back(m);
      }
    } else {
      le = {{"lab_speed_m_s", p.settings.lab_speed()}, {"from", "the default (no recording has a time column)"}};
    }
  }
  HummelSettings s = p.settings;
  s.peak_forces_N = p.peaks_N();
  validate(s);
  return p;
}

}  // namespace ballast::sim
