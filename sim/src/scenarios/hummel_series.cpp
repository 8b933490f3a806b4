// A Hummel series over packing seeds and the quasi-static check: reads the runs' outputs back and
// compares them (hummel_series.h).
#include "ballast/sim/scenarios/hummel_series.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <optional>
#include <sstream>

#include "ballast/shape/io/atomic_file.h"
#include "ballast/shape/report/html.h"
#include "ballast/shape/report/plot.h"
#include "ballast/sim/sim_error.h"

namespace ballast::sim {
namespace {

// The loading branch of one run at one peak, displacement measured from the seating load.
struct Branch {
  std::vector<double> d, f;  // loading branch only, d from the seating point
  std::vector<double> all_d, all_f;  // the whole curve, same origin, for the plot
  double seat_m = 0.0;
  double range_m = 0.0;  // loading branch length from the seating point
};

std::vector<std::vector<std::string>> read_csv(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw SimError(path + ": cannot read the run's output");
  std::vector<std::vector<std::string>> rows;
  std::string line;
  while (std::getline(in, line)) {
    std::vector<std::string> cells;
    std::stringstream ss(line);
    std::string c;
    while (std::getline(ss, c, ',')) cells.push_back(c);
    rows.push_back(std::move(cells));
  }
  if (rows.size() < 2) throw SimError(path + ": no rows");
  return rows;
}

size_t column(const std::vector<std::string>& header, const std::string& name, const std::string& path) {
  const auto it = std::find(header.begin(), header.end(), name);
  if (it == header.end()) throw SimError(path + ": no column '" + name + "'");
  return static_cast<size_t>(it - header.begin());
}

Branch read_branch(const std::string& path, double peak_N, const CurveComparison& cmp) {
  const auto rows = read_csv(path);
  const size_t cd = column(rows[0], "displacement_m", path), cf = column(rows[0], "force_N", path),
               cp = column(rows[0], "phase", path);
  Branch b;
  bool seated = false;
  for (size_t i = 1; i < rows.size(); ++i) {
    const double d = std::stod(rows[i].at(cd)), f = std::stod(rows[i].at(cf));
    const bool load = rows[i].at(cp) == "load";
    if (!seated && load && f >= cmp.seating_fraction * peak_N) {
      seated = true;
      b.seat_m = d;
    }
    b.all_d.push_back(d);
    b.all_f.push_back(f);
    if (seated && load) {
      b.d.push_back(d - b.seat_m);
      b.f.push_back(f);
    }
  }
  if (b.d.size() < 2) throw SimError(path + ": the loading branch never reaches the seating load");
  for (double& d : b.all_d) d -= b.seat_m;
  b.range_m = b.d.back();
  return b;
}

// Force at displacement x on a loading branch (d non-decreasing), linear between records.
double force_at(const Branch& b, double x) {
  const auto it = std::lower_bound(b.d.begin(), b.d.end(), x);
  if (it == b.d.begin()) return b.f.front();
  if (it == b.d.end()) return b.f.back();
  const size_t i = static_cast<size_t>(it - b.d.begin());
  const double t = (x - b.d[i - 1]) / std::max(b.d[i] - b.d[i - 1], 1e-300);
  return b.f[i - 1] + t * (b.f[i] - b.f[i - 1]);
}

double rms_difference(const Branch& a, const Branch& b, double range, int points) {
  double sum = 0.0;
  for (int j = 0; j < points; ++j) {
    const double x = range * j / (points - 1);
    const double e = force_at(a, x) - force_at(b, x);
    sum += e * e;
  }
  return std::sqrt(sum / points);
}

struct MeanSd {
  double mean = 0.0, sd = 0.0;
};

MeanSd mean_sd(const std::vector<double>& v) {
  MeanSd m;
  for (double x : v) m.mean += x;
  m.mean /= static_cast<double>(v.size());
  for (double x : v) m.sd += (x - m.mean) * (x - m.mean);
  m.sd = v.size() > 1 ? std::sqrt(m.sd / static_cast<double>(v.size() - 1)) : 0.0;
  return m;
}

std::string num(double v, int precision) {
  std::ostringstream o;
  o.precision(precision);
  o << v;
  return o.str();
}

// Mass passing 22 mm (the grading's lower sieve) after minus before, percentage points: the mass
// broken out of the 22/32 mm class.
double passing_gain_22mm(const std::string& psd_path) {
  const auto rows = read_csv(psd_path);
  const size_t cs = column(rows[0], "sieve_mm", psd_path), cb = column(rows[0], "passing_before_percent", psd_path),
               ca = column(rows[0], "passing_after_percent", psd_path);
  for (size_t i = 1; i < rows.size(); ++i)
    if (std::stod(rows[i].at(cs)) == 22.0) return std::stod(rows[i].at(ca)) - std::stod(rows[i].at(cb));
  throw SimError(psd_path + ": no 22 mm sieve");
}

struct RunAtPeak {
  const HummelRunRecord* run;
  nlohmann::json result;
  std::string sub;
  Branch branch;
  double passing_gain = 0.0;
};

RunAtPeak run_at_peak(const HummelRunRecord& run, size_t p, const CurveComparison& cmp, const std::string& base) {
  const auto& series = run.summary.at("series");
  if (p >= series.size()) throw SimError(run.label + ": fewer peak forces than the other runs");
  RunAtPeak r;
  r.run = &run;
  r.result = series[p];
  r.sub = run.dir + "/" + r.result.at("directory").get<std::string>();
  r.branch = read_branch(base + "/" + r.sub + "/force_displacement.csv", r.result.at("peak_force_target_N").get<double>(), cmp);
  r.passing_gain = passing_gain_22mm(base + "/" + r.sub + "/psd.csv");
  return r;
}

}  // namespace

nlohmann::json write_hummel_series(const std::vector<HummelRunRecord>& seeds, const HummelRunRecord* speed_check,
                                   const HummelSettings& s, const std::string& dir, const CurveComparison& cmp) {
  if (seeds.size() < 2) throw SimError("a series needs at least two packing seeds");
  if (!(cmp.seating_fraction > 0.0 && cmp.seating_fraction < 1.0) || cmp.points < 2)
    throw SimError("curve comparison: expected a seating fraction in (0, 1) and at least 2 points");
  const size_t peaks = s.peak_forces_N.size();
  const char* colours[] = {"#1f77b4", "#2ca02c", "#9467bd", "#8c564b", "#e377c2", "#17becf", "#bcbd22", "#ff7f0e"};
  nlohmann::json per_peak = nlohmann::json::array();
  std::vector<report::Plot> plots;
  std::ostringstream tables;
  for (size_t p = 0; p < peaks; ++p) {
    const double peak = s.peak_forces_N[p];
    std::vector<RunAtPeak> runs;
    for (const auto& r : seeds) runs.push_back(run_at_peak(r, p, cmp, dir));
    std::optional<RunAtPeak> check;
    const RunAtPeak* same = nullptr;  // the seed run the speed check reruns
    if (speed_check) {
      check = run_at_peak(*speed_check, p, cmp, dir);
      for (const auto& r : runs)
        if (r.run->seed == speed_check->seed) same = &r;
      if (!same) throw SimError(speed_check->label + ": its seed is not in the series");
    }
    double range = 1e300;
    for (const auto& r : runs) range = std::min(range, r.branch.range_m);
    if (check) range = std::min(range, check->branch.range_m);

    std::vector<double> pair_rms;
    for (size_t a = 0; a < runs.size(); ++a)
      for (size_t b = a + 1; b < runs.size(); ++b) pair_rms.push_back(rms_difference(runs[a].branch, runs[b].branch, range, cmp.points));
    double pairs_sq = 0.0;
    for (double x : pair_rms) pairs_sq += x * x;
    const double seeds_rms = std::sqrt(pairs_sq / static_cast<double>(pair_rms.size()));

    // Results per run, from the seating point.
    struct Row {
      std::string label, link;
      double peak_N, dmax, dperm, breaks, work, gain;
    };
    auto row_of = [](const RunAtPeak& r) {
      return Row{r.run->label,
                 r.sub,
                 r.result.at("peak_force_N").get<double>(),
                 r.result.at("max_displacement_m").get<double>() - r.branch.seat_m,
                 r.result.at("permanent_displacement_m").get<double>() - r.branch.seat_m,
                 static_cast<double>(r.result.at("breaks").get<int>()),
                 r.result.at("loading_work_J").get<double>(),
                 r.passing_gain};
    };
    std::vector<Row> rows;
    for (const auto& r : runs) rows.push_back(row_of(r));
    auto stat = [&](double Row::*m) {
      std::vector<double> v;
      for (const Row& r : rows) v.push_back(r.*m);
      return mean_sd(v);
    };
    const MeanSd dmax = stat(&Row::dmax), dperm = stat(&Row::dperm), breaks = stat(&Row::breaks), work = stat(&Row::work),
                 gain = stat(&Row::gain), fpk = stat(&Row::peak_N);
    auto ms = [](const MeanSd& m) { return nlohmann::json{{"mean", m.mean}, {"sd", m.sd}}; };
    nlohmann::json j = {{"peak_force_target_N", peak},
                        {"seeds", seeds.size()},
                        {"compared_range_m", range},
                        {"rms_force_difference_between_seeds_N", {{"rms_over_pairs", seeds_rms},
                                                                  {"min", *std::min_element(pair_rms.begin(), pair_rms.end())},
                                                                  {"max", *std::max_element(pair_rms.begin(), pair_rms.end())}}},
                        {"peak_force_N", ms(fpk)},
                        {"max_displacement_from_seating_m", ms(dmax)},
                        {"permanent_displacement_from_seating_m", ms(dperm)},
                        {"breaks", ms(breaks)},
                        {"loading_work_J", ms(work)},
                        {"passing_22mm_gain_percent_points", ms(gain)}};
    if (check) {
      const double diff = rms_difference(check->branch, same->branch, range, cmp.points);
      const Row c = row_of(*check), o = row_of(*same);
      j["speed_check"] = {{"label", speed_check->label},
                          {"plate_speed_m_s", speed_check->plate_speed_m_s},
                          {"compared_with", same->run->label},
                          {"rms_force_difference_N", diff},
                          {"quasi_static", diff < seeds_rms},
                          {"max_displacement_change_m", c.dmax - o.dmax},
                          {"permanent_displacement_change_m", c.dperm - o.dperm},
                          {"breaks_change", c.breaks - o.breaks}};
      rows.push_back(c);
    }
    per_peak.push_back(j);

    // Table and plot for this peak.
    std::vector<std::vector<std::string>> cells;
    for (const Row& r : rows)
      cells.push_back({report::html_escape(r.label), num(1e-3 * r.peak_N, 4), num(1e3 * r.dmax, 4), num(1e3 * r.dperm, 4),
                       num(r.breaks, 3), num(r.work, 4), num(r.gain, 3),
                       "<a href=\"" + report::html_escape(r.link) + "/summary.json\">summary</a>"});
    auto msrow = [&](const char* what, bool sd) {
      auto v = [&](const MeanSd& m, double scale, int prec) { return num(scale * (sd ? m.sd : m.mean), prec); };
      cells.push_back({what, v(fpk, 1e-3, 4), v(dmax, 1e3, 4), v(dperm, 1e3, 4), v(breaks, 1, 3), v(work, 1, 4), v(gain, 1, 3), ""});
    };
    msrow("mean over seeds", false);
    msrow("standard deviation over seeds", true);
    tables << "<h2>Peak " << num(1e-3 * peak, 4) << " kN</h2>"
           << report::html_table({"run", "peak reached (kN)", "max displacement (mm)", "permanent (mm)", "breaks",
                                  "loading work (J)", "passing 22 mm gain (points)", "outputs"},
                                 cells, 1, 7)
           << "<p>RMS force difference on the loading branch (0 to " << num(1e3 * range, 3)
           << " mm from seating) between two seeds: " << num(1e-3 * seeds_rms, 3) << " kN (RMS over "
           << pair_rms.size() << " pairs; " << num(1e-3 * j["rms_force_difference_between_seeds_N"]["min"].get<double>(), 3)
           << " to " << num(1e-3 * j["rms_force_difference_between_seeds_N"]["max"].get<double>(), 3) << " kN).";
    if (check) {
      const auto& sc = j["speed_check"];
      tables << " " << report::html_escape(speed_check->label) << " against " << report::html_escape(same->run->label) << ": "
             << num(1e-3 * sc["rms_force_difference_N"].get<double>(), 3) << " kN, "
             << (sc["quasi_static"].get<bool>() ? "less than between seeds: the loading is quasi-static."
                                                 : "<b>not less than between seeds: the loading is not quasi-static at this speed.</b>");
    }
    tables << "</p>%%PLOT" << p << "%%";
    report::Plot fd;
    fd.title = "Force on the plate, peak " + num(1e-3 * peak, 4) + " kN";
    fd.xlabel = "plate displacement from the seating load (mm)";
    fd.ylabel = "force (kN)";
    fd.width_px = 640;
    fd.height_px = 380;
    auto add = [&](const RunAtPeak& r, const std::string& colour, double width) {
      report::Series sr;
      sr.title = r.run->label;
      sr.color = colour;
      sr.line_width = width;
      for (size_t k = 0; k < r.branch.all_d.size(); ++k) {
        sr.x.push_back(1e3 * r.branch.all_d[k]);
        sr.y.push_back(1e-3 * r.branch.all_f[k]);
      }
      fd.series.push_back(std::move(sr));
    };
    for (size_t k = 0; k < runs.size(); ++k) add(runs[k], colours[k % 8], 1.2);
    if (check) add(*check, "#000000", 2.0);
    plots.push_back(std::move(fd));
  }

  const auto svgs = report::render_svgs(plots);
  std::string body_tables = tables.str();
  for (size_t p = 0; p < svgs.size(); ++p) {
    const std::string key = "%%PLOT" + std::to_string(p) + "%%";
    body_tables.replace(body_tables.find(key), key.size(), svgs[p]);
  }
  std::ostringstream body;
  body << "<h1>Hummel series over packing seeds</h1><p>" << seeds.size()
       << " packs, each filled from its own seed (rocks and placement), loaded at " << s.plate_speed_m_s << " m/s";
  if (speed_check)
    body << "; " << report::html_escape(speed_check->label) << " reruns the same pack at " << speed_check->plate_speed_m_s
         << " m/s to check that loading is quasi-static";
  body << ". Displacement is measured from the seating load (" << 100.0 * cmp.seating_fraction
       << " % of the peak), so that the free travel above packs of different heights is not counted as scatter; "
          "forces are compared on the loading branch at "
       << cmp.points << " displacements. Every run has its own report:";
  for (const auto& r : seeds) body << " <a href=\"" << report::html_escape(r.dir) << "/report.html\">" << report::html_escape(r.label) << "</a>";
  if (speed_check)
    body << " <a href=\"" << report::html_escape(speed_check->dir) << "/report.html\">" << report::html_escape(speed_check->label) << "</a>";
  body << ".</p>" << body_tables;
  const std::string page = report::html_page("Hummel series", body.str());
  io::write_file_atomically(dir + "/report.html", [&](std::ostream& os) { os << page; });
  nlohmann::json runs_json = nlohmann::json::array();
  for (const auto& r : seeds) runs_json.push_back({{"label", r.label}, {"seed", r.seed}, {"directory", r.dir}, {"plate_speed_m_s", r.plate_speed_m_s}});
  if (speed_check)
    runs_json.push_back({{"label", speed_check->label}, {"seed", speed_check->seed}, {"directory", speed_check->dir},
                         {"plate_speed_m_s", speed_check->plate_speed_m_s}, {"speed_check", true}});
  nlohmann::json out = {{"tool", "ballast hummel"},
                        {"tool_version", BALLAST_VERSION},
                        {"settings", to_json(s)},
                        {"comparison",
                         {{"seating_fraction_of_peak", cmp.seating_fraction},
                          {"points", cmp.points},
                          {"displacement_origin", "the force first reaching the seating load on the loading branch"},
                          {"quasi_static_when", "the speed check's RMS force difference to its seed's run is below the RMS over pairs of seeds"}}},
                        {"runs", runs_json},
                        {"peaks", per_peak}};
  io::write_file_atomically(dir + "/summary.json", [&](std::ostream& os) { os << out.dump(2) << '\n'; });
  return out;
}

}  // namespace ballast::sim
