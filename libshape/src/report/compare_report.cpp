#include "ballast/shape/report/compare_report.h"

#include <cmath>
#include <cstdio>

#include "ballast/shape/report/html.h"
#include "ballast/shape/report/plot.h"
#include "ballast/shape/report/rock_svg.h"

namespace ballast::report {
namespace {

constexpr const char* kColorA = "#1f77b4";
constexpr const char* kColorB = "#d95f02";

// Four significant digits, plain notation where sensible.
std::string num(double x) {
  if (!std::isfinite(x)) return std::isnan(x) ? "–" : (x > 0 ? "∞" : "−∞");
  char buf[40];
  const double ax = std::abs(x);
  if (ax != 0.0 && (ax < 1e-3 || ax >= 1e6))
    std::snprintf(buf, sizeof buf, "%.3e", x);
  else
    std::snprintf(buf, sizeof buf, "%.4g", x);
  return buf;
}

std::string unit_suffix(const std::string& u) { return u == "1" ? "" : " " + u; }

std::string mean_text(const MeanCI& m, double factor) {
  return num(m.mean * factor) + " ± " + num(m.half_width * factor);
}

std::string axis_label(const StatisticComparison& s) {
  return s.label + (s.display_unit == "1" ? " (–)" : " (" + s.display_unit + ")");
}

}  // namespace

std::string compare_report_html(const ReportSet& a, const ReportSet& b, const SetComparison& c,
                                const std::vector<std::string>& notes) {
  if (!a.descriptors || !b.descriptors) throw std::invalid_argument("compare report: descriptors missing");
  const auto stats_a = a.descriptors->statistics(), stats_b = b.descriptors->statistics();
  const double conf = c.options.confidence * 100.0;
  std::string body;
  char buf[512];

  body += "<h1>Shape comparison: " + html_escape(a.label) + " vs " + html_escape(b.label) + "</h1>\n";
  body += "<p class=\"meta\"><span class=\"tag-a\">A</span> " + html_escape(a.path) + " — " +
          std::to_string(a.descriptors->rocks.size()) + " rocks; " + html_escape(a.units) + "</p>\n";
  body += "<p class=\"meta\"><span class=\"tag-b\">B</span> " + html_escape(b.path) + " — " +
          std::to_string(b.descriptors->rocks.size()) + " rocks; " + html_escape(b.units) + "</p>\n";
  size_t differing = 0;
  std::string differing_names;
  for (const auto& s : c.statistics)
    if (s.differs) {
      ++differing;
      differing_names += (differing_names.empty() ? "" : ", ") + s.label;
    }
  std::snprintf(buf, sizeof buf,
                "<p class=\"note\"><b>Verdict at significance level α = %g:</b> %zu of %zu statistics differ",
                c.options.alpha, differing, c.statistics.size());
  body += buf;
  body += differing ? " (" + html_escape(differing_names) + ").</p>\n"
                    : "; the sets are indistinguishable by these tests.</p>\n";
  for (const auto& n : notes) body += "<p class=\"warn\">" + html_escape(n) + "</p>\n";
  body += "<p class=\"meta\">Small-face filter (applied identically to both sets): " + html_escape(c.filter.text()) +
          ". Means are given ± the half-width of the " + num(conf) + " % confidence interval (Student t).</p>\n";

  // The seed paper's check.
  body += "<h2>The seed's check: means, A vs B</h2>\n";
  {
    std::vector<std::vector<std::string>> rows;
    for (const auto& name : seed_table_statistics()) {
      const auto& s = c.find(name);
      rows.push_back({(s.differs ? "!differs!" : "") + html_escape(s.label) +
                          html_escape(s.display_unit == "1" ? "" : " (" + s.display_unit + ")"),
                      mean_text(s.a, s.display_factor), mean_text(s.b, s.display_factor),
                      num((s.b.mean - s.a.mean) / s.a.mean * 100.0) + " %", html_escape(s.verdict)});
    }
    body += html_table({"statistic", "<span class=\"tag-a\">A</span> mean", "<span class=\"tag-b\">B</span> mean",
                        "B − A (rel.)", "verdict"},
                       rows, 1, 4);
  }

  // Every statistic.
  body += "<h2>All statistics</h2>\n";
  {
    std::vector<std::vector<std::string>> rows;
    for (const auto& s : c.statistics) {
      rows.push_back(
          {(s.differs ? "!differs!" : "") + html_escape(s.label) + (s.pooled ? " <small>(pooled)</small>" : ""),
           html_escape(s.display_unit == "1" ? "–" : s.display_unit),
           std::to_string(s.a.n) + " / " + std::to_string(s.b.n), mean_text(s.a, s.display_factor),
           mean_text(s.b, s.display_factor), num(s.ks.d), p_text(s.ks.p, false), s.ad_defined ? num(s.ad.t) : "–",
           s.ad_defined ? p_text(s.ad.p, s.ad.p_clipped) : "–", num(s.wasserstein * s.display_factor),
           num(s.l2 * std::sqrt(s.display_factor)), s.differs ? "differs" : "–"});
    }
    body += html_table({"statistic", "unit", "n A / B", "mean A", "mean B", "KS D", "KS p", "AD T", "AD p",
                        "Wasserstein", "CDF L2", "verdict"},
                       rows, 2, 11);
    body +=
        "<p class=\"meta\">KS: two-sample Kolmogorov–Smirnov, p exact (lattice paths) for n_A·n_B ≤ 10⁷, else "
        "asymptotic with Stephens' correction. AD: k-sample Anderson–Darling (Scholz &amp; Stephens 1987, midrank "
        "A²akN), T its standardised value, p interpolated from their critical values and clipped to [0.001, 0.25]. "
        "Wasserstein = ∫|F_A − F_B| dx in the statistic's unit; CDF L2 = (∫(F_A − F_B)² dx)^½ in the square root "
        "of it. Pooled: one value per face, face corner or edge of every rock (not independent within a rock, so "
        "their p-values are optimistic).</p>\n";
  }

  // Plots: histogram and ECDF per statistic, rendered in one gnuplot run.
  std::vector<Plot> plots;
  for (size_t i = 0; i < c.statistics.size(); ++i) {
    const auto& s = c.statistics[i];
    const auto& va = stats_a[i].values;
    const auto& vb = stats_b[i].values;
    const std::vector<double> edges = common_bin_edges(va, vb, 30);
    Plot h;
    h.title = s.label + ": histogram";
    h.xlabel = axis_label(s);
    h.ylabel = s.display_unit == "1" ? "probability density (–)" : "probability density (1/" + s.display_unit + ")";
    h.series = {histogram_series(va, edges, "A: " + a.label, kColorA, s.display_factor),
                histogram_series(vb, edges, "B: " + b.label, kColorB, s.display_factor)};
    h.key = "top right";
    h.width_px = 540, h.height_px = 300;
    Plot e;
    e.title = s.label + ": empirical CDF";
    e.xlabel = axis_label(s);
    e.ylabel = "cumulative fraction (–)";
    e.series = {ecdf_series(va, "A: " + a.label, kColorA, s.display_factor),
                ecdf_series(vb, "B: " + b.label, kColorB, s.display_factor)};
    e.series[0].line_width = e.series[1].line_width = 2.0;
    e.y_range = std::make_pair(0.0, 1.0);
    e.key = "bottom right";
    e.width_px = 540, e.height_px = 300;
    plots.push_back(std::move(h));
    plots.push_back(std::move(e));
  }
  const std::vector<std::string> svgs = render_svgs(plots);
  body += "<h2>Distributions</h2>\n";
  for (size_t i = 0; i < c.statistics.size(); ++i) {
    const auto& s = c.statistics[i];
    body += "<div class=\"stat\"><h3 id=\"stat-" + html_escape(s.name) + "\">" + html_escape(s.label) +
            (s.pooled ? " (pooled)" : "") + " — " + html_escape(s.verdict) + "</h3>\n";
    std::snprintf(buf, sizeof buf,
                  "<p class=\"meta\">A: %s, B: %s%s; KS D = %s (p %s), AD T = %s (p %s), Wasserstein %s%s.</p>\n",
                  mean_text(s.a, s.display_factor).c_str(), mean_text(s.b, s.display_factor).c_str(),
                  html_escape(unit_suffix(s.display_unit)).c_str(), num(s.ks.d).c_str(), p_text(s.ks.p, false).c_str(),
                  s.ad_defined ? num(s.ad.t).c_str() : "–", s.ad_defined ? p_text(s.ad.p, s.ad.p_clipped).c_str() : "–",
                  num(s.wasserstein * s.display_factor).c_str(), html_escape(unit_suffix(s.display_unit)).c_str());
    body += buf;
    body += "<div class=\"plots\">" + svgs[2 * i] + svgs[2 * i + 1] + "</div></div>\n";
  }

  // Gallery.
  body +=
      "<h2>Example rocks</h2>\n<p class=\"meta\">Orthographic views, each scaled to its frame (form, not size), "
      "flat shading by face normal; sizes in the captions.</p>\n";
  for (const ReportSet* set : {&a, &b}) {
    const bool is_a = set == &a;
    body += "<h3><span class=\"" + std::string(is_a ? "tag-a" : "tag-b") + "\">" + (is_a ? "A" : "B") + "</span> " +
            html_escape(set->label) + "</h3>\n<div class=\"gallery\">\n";
    for (const auto& [name, rock] : set->examples) {
      const RockDescriptors d = describe_rock(rock, c.filter);
      std::snprintf(buf, sizeof buf, "%d faces, %d vertices (filtered); L×I×S %.1f×%.1f×%.1f mm; ψ %.3f",
                    d.faces_filtered, d.vertices_filtered, d.L_m * 1e3, d.I_m * 1e3, d.S_m * 1e3, d.sphericity);
      body += "<figure>" + rock_svg(rock, 170, default_view(), is_a ? "#9fb4c7" : "#cdb49b") + "<figcaption><b>" +
              html_escape(name) + "</b><br>" + html_escape(buf) + "</figcaption></figure>\n";
    }
    body += "</div>\n";
  }

  // Method.
  body += "<h2>Method</h2>\n<ul>\n";
  body += "<li>Small-face filter: " + html_escape(c.filter.text()) + "; filtered edges = V + F − 2.</li>\n";
  body +=
      "<li>L ≥ I ≥ S: extents along the principal axes of inertia; the minimal-width box (exact minimal width, "
      "then the outline's minimal width) gives the sieve size, its intermediate extent.</li>\n";
  body +=
      "<li>Wadell sphericity ψ = π^⅓ (6V)^⅔ / A. Surface-orientation tensor F = (1/A) Σ A_f n_f n_fᵀ with "
      "eigenvalues F1 ≥ F2 ≥ F3; indices F3/F2 and F2/F1 (I/L and S/I for a box).</li>\n";
  std::snprintf(buf, sizeof buf,
                "<li>Verdict: a statistic differs when the KS or the AD p-value is below α = %g. No correction for "
                "the number of statistics; with large sets tiny differences become significant, so read the "
                "distances and plots too.</li>\n",
                c.options.alpha);
  body += buf;
  body += "<li>Units: SI in compare.json; the report shows mm, mm², cm², cm³ and degrees as labelled.</li>\n</ul>\n";

  // Provenance.
  body += "<h2>Provenance</h2>\n";
  for (const ReportSet* set : {&a, &b}) {
    std::string text = set->provenance.dump(2);
    if (text.size() > 20000) text = text.substr(0, 20000) + "\n… (truncated; the full record is in the set's file)";
    body += "<h3>" + std::string(set == &a ? "A" : "B") + ": " + html_escape(set->path) + "</h3>\n<pre>" +
            html_escape(text) + "</pre>\n";
  }
  body += "<p class=\"meta\">Made by ballast " + html_escape(BALLAST_VERSION) + " (ballast compare).</p>\n";
  return html_page("ballast compare: " + a.label + " vs " + b.label, body);
}

}  // namespace ballast::report
