// `ballast compare A B`: the two sets statistic by statistic (means with confidence intervals,
// Kolmogorov–Smirnov and Anderson–Darling tests, Wasserstein and CDF-L2 distances, a verdict) in
// compare.json, and report.html: one self-contained page with the seed's table, every statistic's
// overlaid histograms and CDFs (gnuplot SVG), example rocks of both sets and their provenance.
#include "ballast/shape/shape_stats/compare.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include "../commands.h"
#include "ballast/shape/io/atomic_file.h"
#include "ballast/shape/io/number_text.h"
#include "ballast/shape/io/output_set.h"
#include "ballast/shape/report/compare_report.h"
#include "ballast/shape/report/plot.h"
#include "stats_input.h"

namespace ballast::cli {
namespace {

double median_r_eq(const io::ShapeSet& s) {
  std::vector<double> r;
  for (const auto& e : s.shapes) r.push_back(e.shape.r_eq());
  std::nth_element(r.begin(), r.begin() + r.size() / 2, r.end());
  return r[r.size() / 2];
}

int run(Args& args) {
  const std::string out_dir = args.value_or("out", "");
  CompareOptions options;
  options.alpha = args.number("alpha", options.alpha);
  SmallFaceFilter filter;
  filter.min_face_area_fraction = args.number("min-face-fraction", filter.min_face_area_fraction);
  filter.min_edge_length_ratio = args.number("min-edge-ratio", filter.min_edge_length_ratio);
  const std::string units_a = args.value_or("units-a", ""), units_b = args.value_or("units-b", "");
  const auto label_a = args.value("label-a"), label_b = args.value("label-b");
  const long examples = args.integer_in("examples", 6, 0, 60);
  args.finish();
  if (args.positionals().size() != 2)
    throw CliError("expected two sets A and B, got " + std::to_string(args.positionals().size()) + " (see --help)");
  if (out_dir.empty()) throw CliError("--out DIR is required");
  if (!(options.alpha > 0.0 && options.alpha < 0.5))
    throw CliError("--alpha: expected a significance level between 0 and 0.5, got " + io::exact_decimal(options.alpha));
  if (!(filter.min_face_area_fraction >= 0.0 && filter.min_face_area_fraction < 1.0))
    throw CliError("--min-face-fraction: expected a fraction of the surface from 0 to below 1, got " +
                   io::exact_decimal(filter.min_face_area_fraction));
  if (!(filter.min_edge_length_ratio >= 0.0 && filter.min_edge_length_ratio < 1.0))
    throw CliError("--min-edge-ratio: expected a fraction of r_eq from 0 to below 1, got " +
                   io::exact_decimal(filter.min_edge_length_ratio));
  if (report::find_gnuplot().empty())
    throw CliError("gnuplot not found on PATH: install the Debian package gnuplot-nox (apt-get install gnuplot-nox)");
  io::OutputSet outputs(out_dir);  // an existing file as --out: refused before any work
  outputs.protect(args.positionals());

  LoadedSet A = load_set(args.positionals()[0], "A", "units-a", units_a);
  LoadedSet B = load_set(args.positionals()[1], "B", "units-b", units_b);
  if (label_a) A.label = *label_a;
  if (label_b) B.label = *label_b;

  // Units: in memory both are metres. Say so when the files differ; refuse a size gap that only a
  // unit mix-up explains when a side's unit is unknown.
  std::vector<std::string> notes;
  if (!A.declared_units.empty() && !B.declared_units.empty() && A.declared_units != B.declared_units)
    notes.push_back("Units differ: A is in " + A.declared_units + " and B in " + B.declared_units +
                    "; both were converted to metres on reading (mm x 0.001) and are compared in SI units.");
  const double ra = median_r_eq(A.set), rb = median_r_eq(B.set);
  const double ratio = std::max(ra / rb, rb / ra);
  if (ratio > 100.0) {
    char buf[200];
    std::snprintf(buf, sizeof buf, "A and B differ in size by a factor of %.0f (median r_eq %.4g m vs %.4g m)", ratio,
                  ra, rb);
    if (A.declared_units.empty() || B.declared_units.empty())
      throw CliError(std::string(buf) + " and " + (A.declared_units.empty() ? "A" : "B") +
                     " declares no length unit: state it with --units-" + (A.declared_units.empty() ? "a" : "b") +
                     " mm (or m)");
    notes.push_back(std::string(buf) + ": check the units; the size statistics will all differ.");
  }

  auto describe = [&](const LoadedSet& s, const char* what) {
    SetDescriptors d;
    d.filter = filter;
    d.rocks.reserve(s.set.shapes.size());
    for (const auto& e : s.set.shapes) {
      try {
        d.rocks.push_back(describe_rock(e.shape, filter, &d.pooled));
      } catch (const GeometryError& err) {
        throw CliError(std::string(what) + ": " + s.path + ": shape '" + e.name + "': " + err.what());
      }
    }
    return d;
  };
  const SetDescriptors da = describe(A, "A"), db = describe(B, "B");
  const SetComparison cmp = compare_sets(da, db, options);

  auto report_set = [&](const LoadedSet& s, const SetDescriptors& d) {
    report::ReportSet r;
    r.label = s.label, r.path = s.path, r.units = s.units_line(), r.provenance = s.set.provenance;
    r.descriptors = &d;
    const size_t n = s.set.shapes.size(), k = std::min<size_t>(n, static_cast<size_t>(examples));
    for (size_t i = 0; i < k; ++i) {
      const auto& e = s.set.shapes[i * n / k];
      r.examples.emplace_back(e.name, e.shape);
    }
    return r;
  };
  const std::string html = report::compare_report_html(report_set(A, da), report_set(B, db), cmp, notes);

  nlohmann::json doc = {{"format", "ballast-compare"},
                        {"version", 1},
                        {"tool", "ballast compare"},
                        {"tool_version", BALLAST_VERSION},
                        {"units", "SI: lengths m, areas m^2, volumes m^3; angles deg; counts and ratios dimensionless"},
                        {"a",
                         {{"path", A.path},
                          {"label", A.label},
                          {"rocks", da.rocks.size()},
                          {"units_in_file", A.units_line()},
                          {"provenance", A.set.provenance}}},
                        {"b",
                         {{"path", B.path},
                          {"label", B.label},
                          {"rocks", db.rocks.size()},
                          {"units_in_file", B.units_line()},
                          {"provenance", B.set.provenance}}},
                        {"notes", notes},
                        {"seed_table", seed_table_statistics()}};
  doc.update(cmp.to_json());
  std::vector<std::string> differing;
  for (const auto& s : cmp.statistics)
    if (s.differs) differing.push_back(s.name);
  doc["differing_statistics"] = differing;

  const auto json_path = std::filesystem::path(out_dir) / "compare.json";
  const auto html_path = std::filesystem::path(out_dir) / "report.html";
  io::write_file_atomically(outputs.path("compare.json"), [&](std::ostream& out) { out << doc.dump(2) << '\n'; });
  io::write_file_atomically(outputs.path("report.html"), [&](std::ostream& out) { out << html; });
  outputs.commit();

  for (const auto& n : notes) std::printf("note: %s\n", n.c_str());
  std::printf("A: %s (%zu rocks)   B: %s (%zu rocks)   alpha %g, %g %% confidence intervals\n", A.label.c_str(),
              da.rocks.size(), B.label.c_str(), db.rocks.size(), options.alpha, options.confidence * 100);
  std::printf("  %-28s %22s %22s  %s\n", "statistic", "A mean", "B mean", "verdict");
  for (const auto& name : seed_table_statistics()) {
    const auto& s = cmp.find(name);
    char a[64], b[64];
    std::snprintf(a, sizeof a, "%.4g +- %.2g", s.a.mean * s.display_factor, s.a.half_width * s.display_factor);
    std::snprintf(b, sizeof b, "%.4g +- %.2g", s.b.mean * s.display_factor, s.b.half_width * s.display_factor);
    const std::string label = s.label + (s.display_unit == "1" ? "" : " (" + s.display_unit + ")");
    std::printf("  %-28s %22s %22s  %s\n", label.c_str(), a, b, s.verdict.c_str());
  }
  // When one set was generated with --match against the other, the statistics its match fitted come
  // first: they are what the match promises, the rest may differ by construction (docs/generate.md).
  for (const auto* side : {&B, &A}) {
    const auto& prov = side->set.provenance;
    if (!prov.is_object() || !prov.contains("match") || !prov["match"].is_object() ||
        !prov["match"].contains("targets_in_compare") || !prov["match"]["targets_in_compare"].is_object())
      continue;
    std::vector<std::string> targets, bad;
    for (const auto& [k, v] : prov["match"]["targets_in_compare"].items())
      if (v.is_string()) targets.push_back(v.get<std::string>());
    size_t known = 0;
    for (const auto& t : targets)
      for (const auto& st : cmp.statistics) {
        if (st.name != t) continue;
        ++known;
        if (st.differs) bad.push_back(t);
      }
    std::string list;
    for (const auto& t : bad) list += (list.empty() ? "" : ", ") + t;
    const size_t others = differing.size() - bad.size();
    std::printf("the %zu statistics %s's match targets: %s; %zu other%s differ%s\n", known, side == &B ? "B" : "A",
                bad.empty() ? ("none differs at alpha " + io::exact_decimal(options.alpha)).c_str()
                            : (std::to_string(bad.size()) + " differ (" + list + ")").c_str(),
                others, others == 1 ? "" : "s", others == 1 ? "s" : "");
    break;
  }
  std::printf("%zu of %zu statistics differ%s%s\n", differing.size(), cmp.statistics.size(),
              differing.empty() ? "" : ": ",
              [&] {
                std::string t;
                for (const auto& d : differing) t += (t.empty() ? "" : ", ") + d;
                return t;
              }()
                  .c_str());
  std::printf("wrote %s and %s\n", json_path.c_str(), html_path.c_str());
  return 0;
}

}  // namespace

const Command kCompare{
    "compare",
    "compare two rock sets statistic by statistic: compare.json and a self-contained report.html",
    "usage: ballast compare A B --out DIR [--alpha 0.05] [--min-face-fraction F] [--min-edge-ratio R]\n"
    "                       [--units-a m|mm] [--units-b m|mm] [--label-a NAME] [--label-b NAME] [--examples N]\n\n"
    "For every statistic of `ballast stats` (docs/stats.md): means with 95 % confidence intervals,\n"
    "two-sample Kolmogorov-Smirnov and k-sample Anderson-Darling tests with p-values, the Wasserstein\n"
    "distance and the L2 distance between the CDFs, and a verdict: a statistic differs when either p-value\n"
    "is below alpha. Face, vertex and edge counts are compared after the same small-face filter on both sides.\n\n"
    "  A B                    shape sets (.shapes.json, .off, .obj, .stl, .txt)\n"
    "  --out DIR              writes DIR/compare.json (SI units) and DIR/report.html (opens offline, prints;\n"
    "                         plots by gnuplot, which must be installed: Debian package gnuplot-nox)\n"
    "  --alpha A              significance level of the verdicts (default 0.05)\n"
    "  --min-face-fraction F  faces smaller than F of the rock's surface are not counted (default 0.01)\n"
    "  --min-edge-ratio R     edges shorter than R r_eq are contracted (default 0.05)\n"
    "  --units-a, --units-b   the length unit of a file that declares none (.off, .obj, .stl, .txt; default m).\n"
    "                         Native sets in mm are converted to metres, and the report says so. Sizes that\n"
    "                         differ by more than 100x with a side of unknown unit are refused.\n"
    "  --label-a, --label-b   names for legends (default: folder/file)\n"
    "  --examples N           rocks of each set in the gallery (default 6, 0 to 60, evenly spaced through the set)\n"
    "DIR appears complete or not at all: both files are written into a staging folder beside it first.\n",
    run,
    {}};

}  // namespace ballast::cli
