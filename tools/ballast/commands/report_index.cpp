// `ballast report-index DIR`: one page, DIR/index.html, that links the outputs of the main job's stages
// (scripts/main-job.sh: convert, stats, generate --match, compare, hummel, calibrate, diagnose) and shows
// their key figures, read from the stages' own JSON files. A stage whose output is absent is shown as "not run"; a file
// that is present but unreadable or not what its stage writes is an error (one line, exit 2).
#include <sys/stat.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <sstream>

#include <nlohmann/json.hpp>

#include "../commands.h"
#include "ballast/shape/io/atomic_file.h"
#include "ballast/shape/io/input_file.h"
#include "ballast/shape/io/json_file.h"
#include "ballast/shape/io/output_set.h"
#include "ballast/output/calibration_output.h"
#include "ballast/output/hummel_output.h"
#include "ballast/shape/report/html.h"
#include "ballast/sim/calibrate/diagnosis.h"
#include "ballast/sim/calibrate/statistics.h"

namespace ballast::cli {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using report::html_escape;

// ---- formatting --------------------------------------------------------------------------------

std::string sig(double v, int digits = 3) {
  if (!std::isfinite(v)) return "–";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*g", digits, v);
  return buf;
}

std::string fixed(double v, int decimals) {
  if (!std::isfinite(v)) return "–";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  std::string t = buf;
  if (t[0] == '-' && t.find_first_not_of("-0.") == std::string::npos) t.erase(0, 1);  // no "-0.00"
  return t;
}

double max_of(const std::vector<double>& v) { return v.empty() ? NAN : *std::max_element(v.begin(), v.end()); }

// ---- reading the stages' files -----------------------------------------------------------------

// A stage's JSON file, relative to DIR; nullopt when absent.
std::optional<json> load_json(const fs::path& dir, const std::string& rel) {
  const fs::path p = dir / rel;
  std::error_code ec;
  if (!fs::exists(p, ec)) return std::nullopt;
  return io::read_json_file(p.string());  // IoError (exit 2) for a FIFO, a folder, bad JSON, 1e400
}

// The value at `key` of object `j`, or a CliError naming the file and what is missing.
const json& need(const json& j, const std::string& key, const std::string& file) {
  if (!j.is_object() || !j.contains(key)) throw CliError(file + ": missing '" + key + "'");
  return j.at(key);
}

double need_number(const json& j, const std::string& key, const std::string& file) {
  const json& v = need(j, key, file);
  if (!v.is_number()) throw CliError(file + ": '" + key + "' is not a number");
  return v.get<double>();
}

// The first of `keys` that `j` holds as a number (for files whose layout this command does not own).
std::optional<double> any_number(const json& j, std::initializer_list<const char*> keys) {
  if (!j.is_object()) return std::nullopt;
  for (const char* k : keys)
    if (j.contains(k) && j.at(k).is_number()) return j.at(k).get<double>();
  return std::nullopt;
}

void check_format(const json& j, const std::string& key, const std::string& expected, const std::string& file,
                  const std::string& what) {
  if (!j.is_object() || !j.contains(key) || !j.at(key).is_string() || j.at(key).get<std::string>() != expected)
    throw CliError(file + ": not " + what + " (expected \"" + key + "\": \"" + expected + "\")");
}

// Modification time of DIR/rel, seconds since the epoch (0 when absent).
double mtime(const fs::path& dir, const std::string& rel) {
  struct stat st{};
  if (::stat((dir / rel).c_str(), &st) != 0) return 0.0;
  return static_cast<double>(st.st_mtim.tv_sec) + 1e-9 * static_cast<double>(st.st_mtim.tv_nsec);
}

std::string utc_text(double t) {
  const std::time_t s = static_cast<std::time_t>(t);
  std::tm tm{};
  gmtime_r(&s, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%d %H:%M:%S UTC", &tm);
  return buf;
}

// ---- one stage ---------------------------------------------------------------------------------

struct Stage {
  std::string key;      // convert, stats, generate, compare, hummel (also the name in --times and logs/)
  std::string title;    // section heading
  std::string primary;  // the JSON file whose presence means "ran", relative to DIR
  std::vector<std::string> inputs_from;  // stages whose outputs this one reads (for the staleness check)
  bool ran = false;
  std::string headline;  // key figures, escaped HTML, one line
  std::string body;      // section content, escaped HTML
  std::vector<std::pair<std::string, std::string>> links;  // relative path, label
};

Stage make_stage(std::string key, std::string title, std::string primary, std::vector<std::string> inputs_from) {
  Stage s;
  s.key = std::move(key);
  s.title = std::move(title);
  s.primary = std::move(primary);
  s.inputs_from = std::move(inputs_from);
  return s;
}

std::string link_list(const fs::path& dir, const std::vector<std::pair<std::string, std::string>>& links) {
  std::string s;
  for (const auto& [rel, label] : links) {
    std::error_code ec;
    if (!s.empty()) s += " · ";
    if (fs::exists(dir / rel, ec))
      s += "<a href=\"" + html_escape(rel) + "\">" + html_escape(label) + "</a>";
    else
      s += html_escape(label) + " <span class=\"missing\">(absent)</span>";
  }
  return s;
}

std::string figures_table(const std::vector<std::pair<std::string, std::string>>& rows) {
  std::vector<std::vector<std::string>> r;
  for (const auto& [k, v] : rows) r.push_back({html_escape(k), v});
  return report::html_table({"figure", "value"}, r, 1, 1);
}

// ---- convert -----------------------------------------------------------------------------------

void read_convert(const fs::path& dir, Stage& st) {
  const std::string rel = "convert/convert.json", file = (dir / rel).string();
  const auto j = load_json(dir, rel);
  if (!j) return;
  check_format(*j, "tool", "ballast convert", file, "the output of ballast convert");
  st.ran = true;
  const double converted = need_number(*j, "converted", file);
  const double failed = need_number(*j, "failed", file);
  const json& records = need(*j, "records", file);
  if (!records.is_array()) throw CliError(file + ": 'records' is not an array");

  std::vector<double> faces, rms, haus, vol_err;
  std::vector<std::vector<std::string>> rows;
  std::vector<std::string> failures;
  size_t warned = 0;
  for (const json& r : records) {
    if (r.contains("error")) {
      failures.push_back(r.value("input", std::string("?")) + ": " + r.at("error").dump());
      continue;
    }
    const double f = need_number(r, "faces", file), v = need_number(r, "vertices", file);
    const double rm = need_number(r, "rms_rel", file), h = need_number(r, "hausdorff_rel", file);
    const double req = need_number(r, "r_eq_m", file);
    faces.push_back(f);
    rms.push_back(100 * rm);
    haus.push_back(100 * h);
    std::string dv = "–";
    if (r.contains("volume_scan_m3") && r.at("volume_scan_m3").is_number() && r.contains("volume_poly_m3") &&
        r.at("volume_poly_m3").is_number()) {
      const double e = 100 * (r.at("volume_poly_m3").get<double>() / r.at("volume_scan_m3").get<double>() - 1);
      vol_err.push_back(std::fabs(e));
      dv = fixed(e, 2);
    }
    std::string notes;
    if (r.contains("warnings") && r.at("warnings").is_array())
      for (const json& w : r.at("warnings")) {
        if (!notes.empty()) notes += "; ";
        notes += w.is_string() ? w.get<std::string>() : w.dump();
      }
    if (!notes.empty()) ++warned;
    const std::string name = r.value("name", r.value("input", std::string("?")));
    rows.push_back({html_escape(name), sig(f, 4), sig(v, 4), fixed(1e3 * req, 2), fixed(100 * rm, 2), fixed(100 * h, 2),
                    dv, html_escape(notes)});
  }
  const int total = static_cast<int>(converted + failed);
  st.headline = sig(converted, 6) + " of " + std::to_string(total) + " scans converted";
  if (!faces.empty()) {
    st.headline += "; " + sig(*std::min_element(faces.begin(), faces.end()), 4) + "–" + sig(max_of(faces), 4) +
                   " faces; distance to the scan: rms " + fixed(sim::stats::median(rms), 2) + " % r_eq (median), Hausdorff " +
                   fixed(sim::stats::median(haus), 1) + " % r_eq (median; max " + fixed(max_of(haus), 1) + " %)";
  }
  std::vector<std::pair<std::string, std::string>> figs = {
      {"scans converted", sig(converted, 6) + " of " + std::to_string(total)},
      {"failed", sig(failed, 6)},
  };
  if (!faces.empty()) {
    double sum = 0;
    for (double f : faces) sum += f;
    figs.push_back({"faces per polyhedron (min / mean / max)", sig(*std::min_element(faces.begin(), faces.end()), 4) +
                                                                 " / " + sig(sum / faces.size(), 3) + " / " + sig(max_of(faces), 4)});
    figs.push_back({"rms distance scan–polyhedron, % r_eq (median / max)", fixed(sim::stats::median(rms), 2) + " / " + fixed(max_of(rms), 2)});
    figs.push_back({"Hausdorff distance, % r_eq (median / max)", fixed(sim::stats::median(haus), 2) + " / " + fixed(max_of(haus), 2)});
    if (!vol_err.empty())
      figs.push_back({"|volume error| vs closed scans, % (median / max; " + std::to_string(vol_err.size()) + " closed)",
                      fixed(sim::stats::median(vol_err), 2) + " / " + fixed(max_of(vol_err), 2)});
    figs.push_back({"scans with warnings (open mesh, inferred units, …)", std::to_string(warned)});
  }
  st.body = figures_table(figs);
  if (!rows.empty()) {
    const size_t cap = 60;
    const size_t n = rows.size();
    if (n > cap) rows.resize(cap);
    st.body += "<h3>Per scan</h3>" +
               report::html_table({"scan", "faces", "vertices", "r_eq mm", "rms % r_eq", "Hausdorff % r_eq",
                                   "volume vs scan %", "warnings"},
                                  rows, 1, 7);
    if (n > cap) st.body += "<p class=\"meta\">first " + std::to_string(cap) + " of " + std::to_string(n) + " shown; all in convert.json</p>";
  }
  if (!failures.empty()) {
    st.body += "<div class=\"warn\">Failed:<br>";
    for (const auto& f : failures) st.body += html_escape(f) + "<br>";
    st.body += "</div>";
  }
}

// ---- stats -------------------------------------------------------------------------------------

// Display factor and unit for a statistic's SI unit.
std::pair<double, std::string> display_unit(const std::string& unit) {
  if (unit == "m") return {1e3, "mm"};
  if (unit == "m^2") return {1e6, "mm²"};
  if (unit == "m^3") return {1e6, "cm³"};
  if (unit == "deg") return {1.0, "°"};
  return {1.0, ""};
}

void read_stats(const fs::path& dir, Stage& st) {
  const std::string rel = "stats/summary.json", file = (dir / rel).string();
  const auto j = load_json(dir, rel);
  if (!j) return;
  check_format(*j, "format", "ballast-stats-summary", file, "a ballast stats summary");
  st.ran = true;
  const double rocks = need_number(*j, "rocks", file);
  const json& stats = need(*j, "statistics", file);
  auto mean_of = [&](const std::string& k) -> double {
    return stats.contains(k) ? need_number(stats.at(k), "mean", file) : NAN;
  };
  st.headline = sig(rocks, 6) + " rocks; mean faces " + sig(mean_of("faces_filtered")) + " (filtered), I/L " +
                fixed(mean_of("elongation"), 3) + ", S/I " + fixed(mean_of("flatness"), 3) + ", sphericity " +
                fixed(mean_of("sphericity"), 3);
  std::vector<std::vector<std::string>> rows;
  for (const char* k :
       {"faces_filtered", "vertices_filtered", "faces", "vertices", "elongation", "flatness", "L_over_S", "sphericity",
        "r_eq_m", "sieve_size_m", "face_area_fraction", "face_angle_deg", "dihedral_angle_deg",
        "face_area_fraction_filtered", "face_angle_filtered_deg", "dihedral_angle_filtered_deg"}) {
    if (!stats.contains(k)) continue;
    const json& s = stats.at(k);
    const auto [f, u] = display_unit(s.value("unit", std::string("1")));
    const std::string label = s.value("label", std::string(k)) + (u.empty() ? "" : " (" + u + ")");
    const double ci = s.contains("ci_half_width") && s.at("ci_half_width").is_number() ? s.at("ci_half_width").get<double>() : NAN;
    rows.push_back({html_escape(label), sig(need_number(s, "n", file), 6), sig(f * need_number(s, "mean", file), 4),
                    sig(f * ci, 2), sig(f * need_number(s, "median", file), 4),
                    sig(f * need_number(s, "min", file), 4) + " – " + sig(f * need_number(s, "max", file), 4)});
  }
  st.body = "<p>Set: " + html_escape(j->value("set", std::string("?"))) + " (" + sig(rocks, 6) + " rocks). " +
            html_escape(need(*j, "small_face_filter", file).value("text", std::string())) + ".</p>" +
            report::html_table({"statistic", "n", "mean", "± 95 %", "median", "min – max"}, rows, 1, 6);
}

// ---- generate ----------------------------------------------------------------------------------

std::string settings_text(const json& s, const std::string& file) {
  auto range = [&](const char* k) {
    const json& r = need(s, k, file);
    if (!r.is_array() || r.size() != 2 || !r[0].is_number() || !r[1].is_number())
      throw CliError(file + ": '" + std::string(k) + "' is not a range [lo, hi]");
    return fixed(r[0].get<double>(), 3) + "–" + fixed(r[1].get<double>(), 3);
  };
  return "hard-core " + fixed(need_number(s, "hard_core_ratio", file), 3) + ", I/L " +
         range("elongation_I_over_L_range") + ", S/I " + range("flatness_S_over_I_range") + ", " +
         fixed(need_number(s, "chip_mean_count", file), 1) + " chips/rock (spread " +
         fixed(need_number(s, "chip_count_spread", file), 2) + "), depth " + range("chip_depth_over_r_eq_range") + " r_eq";
}

void read_generate(const fs::path& dir, Stage& st) {
  const std::string rel = "generated/rocks.shapes.json", file = (dir / rel).string();
  const auto j = load_json(dir, rel);
  if (!j) return;
  check_format(*j, "format", "ballast-shapes", file, "a ballast shape set");
  const json& prov = need(*j, "provenance", file);
  if (!prov.contains("generator")) throw CliError(file + ": no generator provenance: not written by ballast generate");
  st.ran = true;
  const json& gen = prov.at("generator");
  const json& res = need(prov, "result", file);
  const double accepted = need_number(res, "accepted", file);
  const double mass = need_number(res, "total_mass_kg", file);
  std::string grading = "?";
  if (gen.contains("grading_mm") && gen.at("grading_mm").is_array() && gen.at("grading_mm").size() == 2)
    grading = sig(gen.at("grading_mm")[0].get<double>()) + "/" + sig(gen.at("grading_mm")[1].get<double>()) + " mm";
  const std::string form = gen.contains("form") ? gen.at("form").value("spec", std::string("?")) : "?";
  double rejected = 0;
  if (res.contains("rejected") && res.at("rejected").is_object())
    for (const auto& [k, v] : res.at("rejected").items())
      if (v.is_number()) rejected += v.get<double>();
  st.headline = sig(accepted, 6) + " rocks, " + sig(mass) + " kg, " + html_escape(grading) + ", " + html_escape(form);
  std::vector<std::pair<std::string, std::string>> figs = {
      {"rocks", sig(accepted, 6) + " (" + sig(rejected, 6) + " cells rejected)"},
      {"total mass", sig(mass, 4) + " kg"},
      {"grading (sieve interval)", html_escape(grading)},
      {"form", html_escape(form)},
      {"seed", gen.contains("seed") ? html_escape(gen.at("seed").dump()) : "?"},
  };
  if (!prov.contains("match")) {
    st.headline += "; no --match (generator defaults)";
    st.body = figures_table(figs) + "<p>Generated without <code>--match</code>: the generator's settings are its defaults.</p>";
    return;
  }
  const json& m = prov.at("match");
  const double before = need_number(m, "total_before", file), after = need_number(m, "total_after", file);
  const json& check = need(m, "check", file);
  const double cb = need_number(check, "total_before", file), ca = need_number(check, "total_after", file);
  auto change = [](double b, double a) { return b > 0 ? " (" + fixed(100 * (a - b) / b, 0) + " %)" : std::string(); };
  st.headline += "; match distance " + fixed(before, 2) + " → " + fixed(after, 2) + ", check " + fixed(cb, 2) + " → " +
                 fixed(ca, 2) + change(cb, ca);
  figs.push_back({"matched to", html_escape(m.value("target", std::string("?"))) + " (" +
                                    sig(need_number(m, "target_rocks", file), 6) + " rocks)"});
  figs.push_back({"search budget", sig(need_number(m, "evaluations", file), 6) + " evaluations of " +
                                       sig(need_number(m, "rocks_per_evaluation", file), 6) + " rocks"});
  figs.push_back({"summed KS distance, search sample (before → after)", fixed(before, 3) + " → " + fixed(after, 3) + change(before, after)});
  figs.push_back({"summed KS distance, check sample of " + sig(need_number(check, "rocks", file), 6) + " rocks",
                  fixed(cb, 3) + " → " + fixed(ca, 3) + change(cb, ca)});
  figs.push_back({"settings before", html_escape(settings_text(need(m, "settings_before", file), file))});
  figs.push_back({"settings found", html_escape(settings_text(need(m, "settings_after", file), file))});
  st.body = figures_table(figs);
  const json& db = need(m, "distance_before", file);
  const json& da = need(m, "distance_after", file);
  const json& cdb = need(check, "distance_before", file);
  const json& cda = need(check, "distance_after", file);
  std::vector<std::vector<std::string>> rows;
  for (const auto& item : db.items()) {
    const std::string& k = item.key();  // not a structured binding: clang 14 cannot capture those
    auto at = [&](const json& o) { return o.contains(k) && o.at(k).is_number() ? fixed(o.at(k).get<double>(), 3) : "–"; };
    rows.push_back({html_escape(k), at(db), at(da), at(cdb), at(cda)});
  }
  rows.push_back({"<b>sum</b>", fixed(before, 3), fixed(after, 3), fixed(cb, 3), fixed(ca, 3)});
  st.body += "<h3>Kolmogorov–Smirnov distance per statistic</h3>" +
             report::html_table({"statistic", "search: before", "after", "check: before", "after"}, rows, 1, 5) +
             "<p class=\"meta\">" + html_escape(need(m, "filter", file).value("text", std::string())) + ".</p>";
}

// ---- compare -----------------------------------------------------------------------------------

// The statistics the generated side's match fitted, as compare.json names them: the match record in
// either set's provenance (generate --match writes `targets_in_compare`); empty when neither has one.
std::vector<std::string> match_targets(const json& cmp, const std::string& file, std::string* filter_note) {
  for (const char* side : {"b", "a"}) {
    if (!cmp.contains(side) || !cmp.at(side).is_object()) continue;
    const json& prov = cmp.at(side).value("provenance", json::object());
    if (!prov.is_object() || !prov.contains("match") || !prov.at("match").is_object()) continue;
    const json& m = prov.at("match");
    if (!m.contains("targets_in_compare")) continue;
    const json& t = m.at("targets_in_compare");
    if (!t.is_object()) throw CliError(file + ": '" + side + ".provenance.match.targets_in_compare' is not an object");
    std::vector<std::string> names;
    for (const auto& [k, v] : t.items()) {
      if (!v.is_string()) throw CliError(file + ": targets_in_compare." + k + " is not a statistic name");
      names.push_back(v.get<std::string>());
    }
    // The match's filter and compare's must be one, else the "filtered" statistics are not the fitted ones.
    const auto mf = any_number(m.value("filter", json::object()), {"min_face_area_fraction"});
    const auto cf = any_number(cmp.value("small_face_filter", json::object()), {"min_face_area_fraction"});
    if (mf && cf && *mf != *cf)
      *filter_note = "The match filtered faces below " + sig(100 * *mf) + " % of the surface and compare below " +
                     sig(100 * *cf) + " %: the filtered statistics here are not exactly the ones the match fitted.";
    return names;
  }
  return {};
}

void read_compare(const fs::path& dir, Stage& st) {
  const std::string rel = "compare/compare.json", file = (dir / rel).string();
  const auto j = load_json(dir, rel);
  if (!j) return;
  check_format(*j, "format", "ballast-compare", file, "the output of ballast compare");
  st.ran = true;
  const json& stats = need(*j, "statistics", file);
  if (!stats.is_array()) throw CliError(file + ": 'statistics' is not an array");
  size_t differ = 0, scale_free = 0, scale_free_differ = 0;
  std::map<std::string, const json*> by_name;
  std::vector<std::string> order;
  for (const json& s : stats) {
    const bool d = need(s, "differs", file).get<bool>();
    const std::string unit = s.value("unit", std::string("1"));
    const std::string name = need(s, "name", file).get<std::string>();
    need(need(s, "ks", file), "d", file);
    by_name[name] = &s;
    order.push_back(name);
    differ += d;
    if (unit == "1" || unit == "deg") {
      ++scale_free;
      scale_free_differ += d;
    }
  }
  auto is_scale_free = [&](const std::string& n) {
    const std::string u = by_name.at(n)->value("unit", std::string("1"));
    return u == "1" || u == "deg";
  };
  auto ks_d = [&](const std::string& n) { return need_number(need(*by_name.at(n), "ks", file), "d", file); };
  auto label_of = [&](const std::string& n) {
    const json& s = *by_name.at(n);
    const auto u = display_unit(s.value("unit", std::string("1"))).second;
    return s.value("label", n) + (u.empty() ? "" : " (" + u + ")");
  };
  // "14.4 → 22.7 (+58 %)": the means of A and B in display units, and B's change.
  auto means = [&](const std::string& n) {
    const json& s = *by_name.at(n);
    const double f = display_unit(s.value("unit", std::string("1"))).first;
    const double ma = need_number(need(s, "a", file), "mean", file), mb = need_number(need(s, "b", file), "mean", file);
    std::string t = sig(f * ma, 4) + " → " + sig(f * mb, 4);
    if (ma != 0) t += " (" + std::string(mb >= ma ? "+" : "") + fixed(100 * (mb - ma) / std::fabs(ma), 0) + " %)";
    return t;
  };
  const std::string alpha = sig(need_number(*j, "alpha", file));

  std::string filter_note;
  std::vector<std::string> targets = match_targets(*j, file, &filter_note);
  std::vector<std::string> unknown;
  for (const auto& t : targets)
    if (!by_name.count(t)) unknown.push_back(t);
  if (!unknown.empty()) {  // compare.json of an older compare without the filtered per-face statistics
    filter_note += std::string(filter_note.empty() ? "" : " ") + "compare.json lacks " +
                   std::to_string(unknown.size()) + " of the statistics the match targets (" + unknown.front() +
                   (unknown.size() > 1 ? ", …" : "") + "): re-run ballast compare.";
    std::erase_if(targets, [&](const std::string& t) { return !by_name.count(t); });
  }
  // In compare's own order (counts, then per rock, then per face), not the match record's.
  std::stable_sort(targets.begin(), targets.end(), [&](const std::string& x, const std::string& y) {
    return std::find(order.begin(), order.end(), x) < std::find(order.begin(), order.end(), y);
  });
  std::vector<std::string> targets_differ, others_differ;
  for (const auto& t : targets)
    if (need(*by_name.at(t), "differs", file).get<bool>()) targets_differ.push_back(t);
  for (const auto& n : order)
    if (need(*by_name.at(n), "differs", file).get<bool>() &&
        std::find(targets.begin(), targets.end(), n) == targets.end())
      others_differ.push_back(n);
  // Scale-free first (they compare shape whatever the sizes), then by how far apart, largest first.
  std::stable_sort(others_differ.begin(), others_differ.end(), [&](const std::string& x, const std::string& y) {
    if (is_scale_free(x) != is_scale_free(y)) return is_scale_free(x);
    return ks_d(x) > ks_d(y);
  });
  auto name_list = [&](const std::vector<std::string>& names, size_t cap) {
    std::string t;
    for (size_t i = 0; i < names.size() && i < cap; ++i)
      t += (t.empty() ? "" : ", ") + label_of(names[i]) + " (KS D " + fixed(ks_d(names[i]), 2) + ")";
    if (names.size() > cap) t += ", …";
    return t;
  };

  const std::string all_line = std::to_string(differ) + " of " + std::to_string(stats.size()) +
                               " statistics differ (scale-free: " + std::to_string(scale_free_differ) + " of " +
                               std::to_string(scale_free) + "), α = " + alpha;
  if (!targets.empty()) {
    const std::string n = std::to_string(targets.size());
    st.headline = targets_differ.empty()
                      ? "matched on the " + n + " targeted statistics (none differs at α = " + alpha + ")"
                      : std::to_string(targets_differ.size()) + " of the " + n +
                            " targeted statistics differ: " + name_list(targets_differ, 7);
    st.headline += "; " + std::to_string(others_differ.size()) + " other" + (others_differ.size() == 1 ? "" : "s") +
                   " differ" + (others_differ.size() == 1 ? "s" : "") +
                   (others_differ.empty() ? "" : ": " + name_list(others_differ, 4));
    st.headline = html_escape(st.headline);
  } else {
    st.headline = html_escape(all_line) +
                  (others_differ.empty() ? "" : html_escape("; scale-free first: " + name_list(others_differ, 4)));
  }
  const json& a = need(*j, "a", file);
  const json& b = need(*j, "b", file);
  std::vector<std::pair<std::string, std::string>> figs = {
      {"A", html_escape(a.value("label", std::string("?")))},
      {"B", html_escape(b.value("label", std::string("?")))},
      {"statistics that differ (KS or AD p < α = " + alpha + ")", html_escape(all_line)},
  };
  if (!targets.empty())
    figs.push_back(
        {"targeted by the match (generate --match)",
         std::to_string(targets.size() - targets_differ.size()) + " of " + std::to_string(targets.size()) + " agree"});
  st.body = figures_table(figs);
  if (!filter_note.empty()) st.body += "<p class=\"warn\">" + html_escape(filter_note) + "</p>";

  auto stat_row = [&](const std::string& n) {
    const json& s = *by_name.at(n);
    const json& ad = s.value("anderson_darling", json::object());
    const auto adp = any_number(ad, {"p"});
    const bool clipped = ad.is_object() && ad.value("p_clipped", false);
    const std::string ad_text = !adp                       ? "–"
                                : clipped && *adp <= 0.001 ? "< 0.001"
                                : clipped                  ? "> " + sig(*adp)
                                                           : sig(*adp, 2);
    const auto ksp = any_number(need(s, "ks", file), {"p"});
    return std::vector<std::string>{
        (need(s, "differs", file).get<bool>() ? "!differs!" : "") + html_escape(label_of(n)),
        html_escape(means(n)),
        fixed(ks_d(n), 3),
        ksp ? sig(*ksp, 2) : "–",
        ad_text,
        html_escape(s.value("verdict", std::string()))};
  };
  const std::vector<std::string> columns = {"statistic", "mean A → B", "KS D", "KS p", "AD p", "verdict"};
  if (!targets.empty()) {
    std::vector<std::vector<std::string>> rows;
    for (const auto& t : targets) rows.push_back(stat_row(t));
    st.body += "<h3>The statistics the match targets</h3>" + report::html_table(columns, rows, 1, 6) +
               "<p class=\"meta\">These are the very values <code>generate --match</code> fits (its summed "
               "Kolmogorov–Smirnov distance), after the same small-face filter on both sides.</p>";
  }
  if (!others_differ.empty()) {
    std::vector<std::vector<std::string>> rows;
    for (const auto& n : others_differ) rows.push_back(stat_row(n));
    st.body += "<h3>" + std::string(targets.empty() ? "Statistics that differ" : "Other statistics that differ") +
               ", scale-free first</h3>" + report::html_table(columns, rows, 1, 6);
    bool as_built = false;
    for (const auto& n : others_differ)
      as_built = as_built || (by_name.count(n + "_filtered") || n == "faces" || n == "vertices" || n == "edges" ||
                              n == "face_angle_deg" || n == "dihedral_angle_deg" || n == "mean_face_area_m2");
    if (as_built && !targets.empty())
      st.body +=
          "<p class=\"note\">The match does not target these. The counts as built and the unfiltered "
          "per-face values include the faces below the small-face filter, which a generated rock has (a "
          "Voronoi cell and its chips leave many) and a converted scan cannot (the converter keeps no face "
          "below 0.5 % of the surface); their filtered counterparts are among the targeted ones above.</p>";
  }
  std::vector<std::vector<std::string>> rows;
  if (j->contains("seed_table") && j->at("seed_table").is_array())
    for (const json& n : j->at("seed_table")) {
      if (!n.is_string() || !by_name.count(n.get<std::string>())) continue;
      const json& s = *by_name.at(n.get<std::string>());
      const auto [f, u] = display_unit(s.value("unit", std::string("1")));
      auto mean_ci = [&, f = f](const json& side) {
        return sig(f * need_number(side, "mean", file), 4) + " ± " + sig(f * need_number(side, "ci_half_width", file), 2);
      };
      std::string row0 = (need(s, "differs", file).get<bool>() ? "!differs!" : "") +
                         html_escape(s.value("label", n.get<std::string>()) + (u.empty() ? "" : " (" + u + ")"));
      rows.push_back({row0, mean_ci(need(s, "a", file)), mean_ci(need(s, "b", file)),
                      fixed(need_number(need(s, "ks", file), "d", file), 3), html_escape(s.value("verdict", std::string()))});
    }
  if (by_name.count("sieve_size_m")) {  // sets of different sizes: say which statistics to read
    const json& s = *by_name.at("sieve_size_m");
    const double ma = need_number(need(s, "a", file), "mean", file), mb = need_number(need(s, "b", file), "mean", file);
    if (ma > 0 && mb > 0 && std::max(ma / mb, mb / ma) > 1.2)
      st.body += "<p class=\"note\">The sets differ in size (mean sieve size " + fixed(1e3 * ma, 1) + " mm vs " +
                 fixed(1e3 * mb, 1) + " mm), so the size statistics (lengths, areas, volumes) differ by construction; "
                 "the scale-free ones (counts, ratios, angles) compare shape.</p>";
  }
  if (!rows.empty())
    st.body +=
        "<h3>The seed paper's check</h3><p class=\"meta\">Its per-face values (face area, angles) are as built, "
        "unfiltered.</p>" +
        report::html_table({"statistic", "A mean ± 95 %", "B mean ± 95 %", "KS D", "verdict"}, rows, 1, 4);
  if (j->contains("notes") && j->at("notes").is_array())
    for (const json& n : j->at("notes")) st.body += "<p class=\"note\">" + html_escape(n.is_string() ? n.get<std::string>() : n.dump()) + "</p>";
}

// ---- hummel ------------------------------------------------------------------------------------

// A stage's file that must hold a JSON object: nullopt when absent; present, the stage ran.
std::optional<json> load_stage_object(const fs::path& dir, const std::string& rel, Stage& st) {
  auto j = load_json(dir, rel);
  if (!j) return j;
  if (!j->is_object()) throw CliError((dir / rel).string() + ": expected a JSON object");
  st.ran = true;
  return j;
}

// Scalars of an object (and of its objects, one level down), as "key" / "object.key" rows.
void scalar_rows(const json& j, const std::string& prefix, int depth, std::vector<std::vector<std::string>>& rows) {
  for (const auto& [k, v] : j.items()) {
    if (rows.size() >= 40) return;
    if (v.is_object()) {
      if (depth > 0) scalar_rows(v, prefix + k + ".", depth - 1, rows);
    } else if (v.is_number()) {
      rows.push_back({html_escape(prefix + k), sig(v.get<double>(), 6)});
    } else if (v.is_string() || v.is_boolean()) {
      std::string s = v.is_string() ? v.get<std::string>() : v.dump();
      if (s.size() > 160) s = s.substr(0, 157) + "…";
      rows.push_back({html_escape(prefix + k), html_escape(s)});
    }
  }
}

void read_hummel(const fs::path& dir, Stage& st) {
  const std::string rel = "hummel/summary.json", file = (dir / rel).string();
  const auto j = load_stage_object(dir, rel, st);
  if (!j) return;
  // One record per peak force in "series", read by the names hummel_output.h's writer uses; a record
  // without one of them is not this command's output.
  namespace k = output::hummel_keys;
  const json& series = need(*j, k::series, file);
  if (!series.is_array()) throw CliError(file + ": '" + k::series + "' is not an array of per-peak records");
  std::vector<std::vector<std::string>> rows;
  std::string headline;
  for (const json& r : series) {
    const double target = need_number(r, k::peak_target_N, file), peak = need_number(r, k::peak_N, file);
    const double breaks = need_number(r, k::breaks, file);
    headline += std::string(headline.empty() ? "" : "; ") + "to " + sig(1e-3 * target, 4) +
                " kN: peak force " + fixed(1e-3 * peak, 1) + " kN, " + sig(breaks, 6) + " breaks";
    rows.push_back({fixed(1e-3 * target, 1), fixed(1e-3 * peak, 1), fixed(1e3 * need_number(r, k::max_displacement_m, file), 2),
                    fixed(1e3 * need_number(r, k::permanent_displacement_m, file), 2), sig(breaks, 6),
                    sig(need_number(r, k::rocks_before, file), 6) + " → " + sig(need_number(r, k::rocks_after, file), 6),
                    fixed(need_number(r, k::wall_s, file), 1)});
  }
  if (rows.empty()) throw CliError(file + ": '" + k::series + "' holds no peak");
  st.headline = html_escape(headline);
  st.body = report::html_table({"peak target kN", "peak reached kN", "max displacement mm", "permanent mm", "breaks",
                                "rocks before → after", "wall s"},
                               rows, 0, 7);
  std::vector<std::vector<std::string>> more;
  if (j->contains(k::filling) && j->at(k::filling).is_object()) scalar_rows(j->at(k::filling), std::string(k::filling) + ".", 0, more);
  scalar_rows(*j, "", 0, more);
  if (!more.empty())
    st.body += "<h3>Filling and other figures</h3>" + report::html_table({"summary.json", "value"}, more, 1, 1) +
               "<p class=\"meta\">Settings and the whole record: summary.json and report.html.</p>";
}

// ---- calibrate, diagnose -----------------------------------------------------------------------
// ballast calibrate writes calibrate/calibration.json, ballast diagnose diagnose/diagnosis.json; both
// are read by the names their writers use (output::calibration_keys, sim::diagnosis_keys): calibration
// `best` {parameter: {value, lo95, hi95, determined}} and `chi2_per_dof`; diagnosis `verdict`,
// `mechanism`, `misfit_before`, `misfit_after` and `report` (a path relative to diagnose/).

std::string number_or_text(const json& v, int digits = 4) {
  if (v.is_number()) return sig(v.get<double>(), digits);
  if (v.is_string()) return v.get<std::string>();
  if (v.is_boolean()) return v.get<bool>() ? "yes" : "no";
  return v.is_null() ? "–" : v.dump();
}

void read_calibrate(const fs::path& dir, Stage& st) {
  const std::string rel = "calibrate/calibration.json", file = (dir / rel).string();
  const auto j = load_stage_object(dir, rel, st);
  if (!j) return;
  namespace k = output::calibration_keys;
  const json& best = need(*j, k::best, file);
  if (!best.is_object()) throw CliError(file + ": '" + k::best + "' is not an object of parameters");
  std::vector<std::vector<std::string>> rows;
  size_t determined = 0;
  for (const auto& [name, p] : best.items()) {
    const json& det_v = need(p, k::determined, file);
    if (!det_v.is_boolean()) throw CliError(file + ": best." + name + "." + k::determined + " is not true or false");
    const bool det = det_v.get<bool>();
    determined += det;
    rows.push_back({html_escape(name), html_escape(number_or_text(need(p, k::value, file))),
                    html_escape(number_or_text(need(p, k::lo95, file)) + " – " + number_or_text(need(p, k::hi95, file))),
                    det ? "yes" : "<span class=\"missing\">no</span>"});
  }
  // A campaign whose best point failed has no misfit (the writer leaves the key out).
  const bool has_chi2 = j->contains(k::chi2_per_dof);
  const double chi2 = has_chi2 ? need_number(*j, k::chi2_per_dof, file) : 0.0;
  st.headline = std::to_string(best.size()) + " parameters, " + std::to_string(determined) + " determined" +
                (has_chi2 ? "; χ²/dof " + sig(chi2, 3) : "");
  st.body = figures_table({{"parameters fitted", std::to_string(best.size())},
                           {"determined (95 % interval inside the search range)", std::to_string(determined)},
                           {"χ² per degree of freedom", has_chi2 ? sig(chi2, 4) : "–"}});
  if (!rows.empty())
    st.body +=
        "<h3>Best fit</h3>" + report::html_table({"parameter", "value", "95 % interval", "determined"}, rows, 1, 3);
}

void read_diagnose(const fs::path& dir, Stage& st) {
  const std::string rel = "diagnose/diagnosis.json", file = (dir / rel).string();
  const auto j = load_stage_object(dir, rel, st);
  if (!j) return;
  namespace k = sim::diagnosis_keys;
  const std::string verdict = number_or_text(need(*j, k::verdict, file));
  const json& mech = need(*j, k::mechanism, file);  // null when the verdict names none
  const std::string mechanism = mech.is_null() ? "–" : number_or_text(mech);
  const double before = need_number(*j, k::misfit_before, file), after = need_number(*j, k::misfit_after, file);
  st.headline = html_escape("verdict: " + verdict + (mechanism != "–" ? " (" + mechanism + ")" : "") + "; misfit " +
                            sig(before, 3) + " → " + sig(after, 3));
  st.body = figures_table({{"verdict", "<b>" + html_escape(verdict) + "</b>"},
                           {"mechanism", html_escape(mechanism)},
                           {"misfit before → after", sig(before, 4) + " → " + sig(after, 4)}});
  const json& rep = need(*j, k::report, file);
  const std::string r = rep.is_string() ? rep.get<std::string>() : "";
  if (r.empty() || fs::path(r).is_absolute() || r.find("..") != std::string::npos)
    throw CliError(file + ": '" + k::report + "' must be a path relative to diagnose/, got " + rep.dump());
  st.links.push_back({"diagnose/" + r, "diagnosis report"});
}

// ---- times -------------------------------------------------------------------------------------

// "name<TAB or spaces>seconds" per line, as scripts/main-job.sh writes.
std::vector<std::pair<std::string, double>> read_times(const std::string& path) {
  std::string text;
  try {
    text = io::read_input_file(path);
  } catch (const io::IoError& e) {
    throw CliError(std::string("--times: ") + e.what());
  }
  std::istringstream in(text);
  std::vector<std::pair<std::string, double>> out;
  std::string line;
  int no = 0;
  while (std::getline(in, line)) {
    ++no;
    if (line.empty() || line[0] == '#') continue;
    std::istringstream ls(line);
    std::string name, secs, extra;
    ls >> name >> secs;
    if (name.empty() || secs.empty() || (ls >> extra))
      throw CliError("--times: " + path + " line " + std::to_string(no) + ": expected 'STAGE SECONDS', got '" + line + "'");
    const double s = parse_number(secs, "--times: " + path + " line " + std::to_string(no));
    if (s < 0) throw CliError("--times: " + path + " line " + std::to_string(no) + ": negative time");
    out.emplace_back(name, s);
  }
  return out;
}

// ---- the page ----------------------------------------------------------------------------------

int run(Args& args) {
  const auto times_path = args.value("times");
  args.finish();
  if (args.positionals().size() != 1)
    throw CliError("expected one DIR: the output folder of the main job (see --help)");
  const fs::path dir = args.positionals()[0];
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) throw CliError(dir.string() + ": not a directory");
  // One output, DIR/index.html, written atomically (no staging folder: the stages' outputs in DIR are
  // its inputs); a folder in its place is refused before anything is read.
  io::check_output_file((dir / "index.html").string(), "DIR");
  std::vector<std::pair<std::string, double>> times;
  if (times_path) times = read_times(*times_path);

  std::vector<Stage> stages = {
      make_stage("convert", "1. Scans to convex polyhedra (ballast convert)", "convert/convert.json", {}),
      make_stage("stats", "2. Shape statistics of the converted rocks (ballast stats)", "stats/summary.json", {"convert"}),
      make_stage("generate", "3. A matched generated set (ballast generate --match)", "generated/rocks.shapes.json", {"convert"}),
      make_stage("compare", "4. Generated vs converted (ballast compare)", "compare/compare.json", {"convert", "generate"}),
      make_stage("hummel", "5. Hummel test on the generated set (ballast hummel)", "hummel/summary.json", {"generate"}),
      make_stage("calibrate", "6. Calibration on the bundled recordings (ballast calibrate)",
                 "calibrate/calibration.json", {}),
      make_stage("diagnose", "7. Diagnosis of the calibration (ballast diagnose)", "diagnose/diagnosis.json",
                 {"calibrate"}),
  };
  void (*const readers[])(const fs::path&, Stage&) = {read_convert, read_stats,     read_generate, read_compare,
                                                      read_hummel,  read_calibrate, read_diagnose};
  for (size_t i = 0; i < stages.size(); ++i) {
    try {
      readers[i](dir, stages[i]);
    } catch (const json::exception& e) {  // a value of the wrong type: name the file
      throw CliError((dir / stages[i].primary).string() + ": unexpected content (" + e.what() + ")");
    }
  }
  stages[0].links = {{"convert/index.html", "scan beside polyhedron (3D)"}, {"convert/convert.json", "convert.json"},
                     {"convert/shapes.shapes.json", "shapes.shapes.json"}};
  stages[1].links = {{"stats/summary.json", "summary.json"}, {"stats/shapes.csv", "shapes.csv"}};
  stages[2].links = {{"generated/rocks.shapes.json", "rocks.shapes.json (provenance: generator, match)"}};
  stages[3].links = {{"compare/report.html", "report.html"}, {"compare/compare.json", "compare.json"}};
  stages[4].links = {{"hummel/report.html", "report.html"}, {"hummel/summary.json", "summary.json"}};
  stages[5].links.insert(stages[5].links.begin(), {{"calibrate/report.html", "report.html"},
                                                   {"calibrate/calibration.json", "calibration.json"}});
  stages[6].links.insert(stages[6].links.begin(), {"diagnose/diagnosis.json", "diagnosis.json"});
  size_t ran = 0;
  for (auto& s : stages) {
    ran += s.ran;
    if (fs::exists(dir / "logs" / (s.key + ".log"), ec)) s.links.push_back({"logs/" + s.key + ".log", "console output"});
  }
  if (ran == 0)
    throw CliError(dir.string() + ": holds none of convert/convert.json, stats/summary.json, generated/rocks.shapes.json, "
                   "compare/compare.json, hummel/summary.json, calibrate/calibration.json, diagnose/diagnosis.json "
                   "(expected the output folder of scripts/main-job.sh)");

  auto time_of = [&](const std::string& key) -> std::string {
    for (const auto& [n, s] : times)
      if (n == key) return fixed(s, 1) + " s";
    return "";
  };
  auto stale = [&](const Stage& s) -> std::string {
    if (!s.ran) return "";
    const double t = mtime(dir, s.primary);
    std::string older;
    for (const auto& up : s.inputs_from)
      for (const auto& u : stages)
        if (u.key == up && u.ran && mtime(dir, u.primary) > t) older += (older.empty() ? "" : ", ") + u.key;
    return older.empty() ? "" : "older than the output of " + older + ": re-run this stage";
  };

  std::string body = "<h1>ballast: the main job</h1>\n<p class=\"meta\">" + html_escape(fs::absolute(dir).lexically_normal().string()) +
                     " — scans → polyhedra → statistics → matched generated rocks → comparison → Hummel test → "
                     "calibration → diagnosis. "
                     "Written by <code>ballast report-index</code> " BALLAST_VERSION
                     " from the stages' own files; every figure below is read from them.</p>\n";
  std::vector<std::vector<std::string>> overview;
  for (const auto& s : stages) {
    const std::string warn = stale(s);
    overview.push_back({"<a href=\"#" + s.key + "\">" + html_escape(s.key) + "</a>",
                        s.ran ? (warn.empty() ? "ran" : "<span class=\"missing\">ran; " + html_escape(warn) + "</span>")
                              : "<span class=\"missing\">not run</span>",
                        s.ran ? s.headline : "", link_list(dir, s.links), html_escape(time_of(s.key))});
  }
  body += "<h2>Stages</h2>" + report::html_table({"stage", "status", "key figures", "outputs", "time"}, overview, 4, 5);

  for (const auto& s : stages) {
    body += "<div class=\"stage\"><h2 id=\"" + s.key + "\">" + html_escape(s.title) + "</h2>\n";
    if (!s.ran) {
      body += "<p class=\"warn\"><b>not run</b>: " + html_escape(s.primary) + " is absent in this folder.";
      if (s.key == "hummel") body += " (The Hummel command may not be in this build yet: <code>ballast hummel --help</code>.)";
      if (s.key == "calibrate" || s.key == "diagnose")
        body += " (The main job runs <code>ballast " + s.key + "</code> when this build has it: <code>ballast " +
                s.key + " --help</code>.)";
      body += "</p></div>\n";
      continue;
    }
    body += "<p>Outputs: " + link_list(dir, s.links) + ". Written " + html_escape(utc_text(mtime(dir, s.primary))) +
            (time_of(s.key).empty() ? "" : ", took " + html_escape(time_of(s.key))) + ".</p>\n";
    const std::string warn = stale(s);
    if (!warn.empty()) body += "<p class=\"warn\">" + html_escape(s.primary + " is " + warn) + ".</p>";
    body += s.body + "</div>\n";
  }
  if (!times.empty()) {
    std::vector<std::vector<std::string>> rows;
    double total = 0;
    for (const auto& [n, t] : times) {
      rows.push_back({html_escape(n), fixed(t, 1)});
      total += t;
    }
    rows.push_back({"<b>total</b>", fixed(total, 1)});
    body += "<h2 id=\"times\">Times</h2>" + report::html_table({"step", "seconds"}, rows, 1, 2) +
            "<p class=\"meta\">Wall-clock seconds per step, from " + html_escape(*times_path) + ".</p>";
  }
  body +=
      "<style>.missing { color: #a04000; } .stage { break-inside: auto; } td a { white-space: nowrap; }</style>\n";

  const fs::path out = dir / "index.html";
  io::write_file_atomically(out.string(), [&](std::ostream& os) { os << report::html_page("ballast: the main job", body); });
  std::string ran_list, missing_list;
  for (const auto& s : stages) {
    std::string& list = s.ran ? ran_list : missing_list;
    list += (list.empty() ? "" : ", ") + s.key;
  }
  std::printf("wrote %s: %zu of %zu stages (%s)%s\n", out.string().c_str(), ran, stages.size(), ran_list.c_str(),
              missing_list.empty() ? "" : ("; not run: " + missing_list).c_str());
  return 0;
}

}  // namespace

const Command kReportIndex{
    "report-index", "one page (DIR/index.html) linking the main job's stage reports, with their key figures",
    "usage: ballast report-index DIR [--times FILE]\n"
    "\n"
    "Reads the outputs of the main job's stages in DIR (scripts/main-job.sh writes them to out/) and writes\n"
    "DIR/index.html: one self-contained page (no external resources; prints) with a row per stage, links to\n"
    "its reports and files, and its key figures taken from its JSON output:\n"
    "  convert/convert.json         scans converted, faces, fidelity (rms and Hausdorff distance, volume)\n"
    "  stats/summary.json           rocks and the main shape statistics\n"
    "  generated/rocks.shapes.json  rocks, mass, grading; with --match: KS distances before and after, on\n"
    "                               the search and the check sample, and the settings found\n"
    "  compare/compare.json         the statistics the match targets (named by the generated set's match\n"
    "                               record) and whether they agree; the others that differ, scale-free first,\n"
    "                               with the means of both sets and the KS distance; the seed paper's table\n"
    "  hummel/summary.json          peak force, breaks and the summary's other figures\n"
    "  calibrate/calibration.json   best fit per parameter (value, 95 % interval, determined) and chi2/dof\n"
    "  diagnose/diagnosis.json      verdict, mechanism, misfit before and after, and its report\n"
    "Links also convert/index.html, compare/report.html, hummel/report.html, calibrate/report.html and\n"
    "logs/<stage>.log when present.\n"
    "A stage whose file is absent is shown as \"not run\"; one older than its inputs is flagged. A file that\n"
    "is present but not valid is an error.\n"
    "  --times FILE   wall-clock times, one 'STAGE SECONDS' line per step, shown in the page\n",
    run,
    {}};

}  // namespace ballast::cli
