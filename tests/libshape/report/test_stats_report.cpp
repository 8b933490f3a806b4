// Report building blocks: gnuplot SVG plots (test_resources.h: skipped where gnuplot is absent, failed under CI), the
// rock renderer, HTML escaping, and the whole compare report.
#include <catch2/catch.hpp>
#include <cstdlib>
#include <regex>
#include <set>

#include "ballast/shape/report/compare_report.h"
#include "ballast/shape/report/html.h"
#include "ballast/shape/report/plot.h"
#include "ballast/shape/report/rock_svg.h"
#include "shape_fixtures.h"
#include "test_resources.h"

using namespace ballast;
using namespace ballast::report;

namespace {

std::set<std::string> ids_of(const std::string& svg) {
  std::set<std::string> ids;
  const std::regex id_re("id=['\"]([^'\"]+)['\"]");
  for (auto it = std::sregex_iterator(svg.begin(), svg.end(), id_re); it != std::sregex_iterator(); ++it)
    ids.insert((*it)[1]);
  return ids;
}

}  // namespace

TEST_CASE("stats: gnuplot plots come back as inline SVG with unique ids", "[stats][report]") {
  if (!test::installed(!find_gnuplot().empty(), "gnuplot (Debian package gnuplot-nox)")) return;
  Plot p;
  p.title = "force \"curve\"";
  p.xlabel = "displacement (mm)";
  p.ylabel = "force (kN)";
  Series line;
  line.title = "test 1";
  line.style = Series::Style::linespoints;
  line.x = {0, 1, 2, 3};
  line.y = {0, 2, 3, 3.5};
  line.color = "#1f77b4";
  const std::vector<double> values = {1, 2, 2, 3, 3, 3, 4};
  const auto edges = common_bin_edges(values, values);
  Plot h;
  h.xlabel = "x (1)";
  h.ylabel = "density";
  h.series = {histogram_series(values, edges, "A", "#d95f02"), ecdf_series(values, "A", "#1f77b4")};
  p.series = {line};
  const auto svgs = render_svgs({p, h});
  REQUIRE(svgs.size() == 2);
  for (const auto& svg : svgs) {
    CHECK(svg.rfind("<svg", 0) == 0);
    CHECK(svg.find("<?xml") == std::string::npos);
    CHECK(svg.find("</svg>") != std::string::npos);
  }
  CHECK(svgs[0].find("displacement (mm)") != std::string::npos);
  CHECK(svgs[0].find("force \"curve\"") != std::string::npos);  // quotes survive gnuplot's string syntax
  // Element ids of the two plots never collide (gnuplot reuses gpPt0.. in every file).
  const auto a = ids_of(svgs[0]), b = ids_of(svgs[1]);
  REQUIRE_FALSE(a.empty());
  for (const auto& id : a) CHECK(b.count(id) == 0);
  // Histogram helper: integer data get one bin per integer, and the density integrates to 1.
  REQUIRE(edges.size() == 5);
  CHECK(edges.front() == 0.5);
  const Series hs = histogram_series(values, edges, "A", "");
  double area = 0.0;
  for (size_t i = 0; i < hs.y.size(); ++i) area += hs.y[i] * hs.width[i];
  CHECK(area == Approx(1.0));
  // ECDF: starts at 0, ends at 1, one step per distinct value.
  const Series e = ecdf_series(values, "A", "");
  CHECK(e.y.front() == 0.0);
  CHECK(e.y.back() == 1.0);
  CHECK(e.x.size() == 5);
}

TEST_CASE("stats: a missing gnuplot is one clear error naming the package", "[stats][report]") {
  const char* old = std::getenv("PATH");
  const std::string saved = old ? old : "";
  setenv("PATH", "/nonexistent-ballast-test", 1);
  Plot p;
  std::string message;
  try {
    render_svg(p);
  } catch (const PlotError& e) {
    message = e.what();
  }
  setenv("PATH", saved.c_str(), 1);
  CHECK(message.find("gnuplot-nox") != std::string::npos);
  CHECK(message.find('\n') == std::string::npos);
}

TEST_CASE("stats: rock rendering shows the faces turned to the viewer", "[stats][report]") {
  const std::string svg = rock_svg(test::cube(0.02), 120);
  CHECK(svg.rfind("<svg", 0) == 0);
  size_t polygons = 0;
  for (size_t at = svg.find("<polygon"); at != std::string::npos; at = svg.find("<polygon", at + 1)) ++polygons;
  CHECK(polygons == 3);  // an oblique view of a cube shows three faces
  CHECK(rock_svg(test::octahedron(0.02)).find("<polygon") != std::string::npos);
}

TEST_CASE("stats: HTML escaping and tables", "[stats][report]") {
  CHECK(html_escape("a<b & \"c\" 'd'>") == "a&lt;b &amp; &quot;c&quot; &#39;d&#39;&gt;");
  const std::string t = html_table({"name", "value"}, {{"!differs!x", "1"}, {"y", "2"}});
  CHECK(t.find("<tr class=\"differs\"><td>x</td>") != std::string::npos);
  CHECK(t.find("<td class=\"num\">2</td>") != std::string::npos);
  const std::string page = html_page("t", "<p>body</p>");
  CHECK(page.rfind("<!DOCTYPE html>", 0) == 0);
  CHECK(page.find("http") == std::string::npos);  // nothing fetched from anywhere
}

TEST_CASE("stats: the compare report is one self-contained page", "[stats][report]") {
  if (!test::installed(!find_gnuplot().empty(), "gnuplot (Debian package gnuplot-nox)")) return;
  Rng rng(5);
  const auto rocks_a = test::random_family(rng, 12), rocks_b = test::random_family(rng, 10);
  const SetDescriptors da = describe_set(rocks_a), db = describe_set(rocks_b);
  const SetComparison c = compare_sets(da, db);
  ReportSet a, b;
  a.label = "first<set>", a.path = "a.shapes.json", a.units = "m", a.provenance = {{"seed", 5}}, a.descriptors = &da;
  b.label = "second", b.path = "b.shapes.json", b.units = "m", b.provenance = {{"tool", "test"}}, b.descriptors = &db;
  a.examples = {{"rock_a", rocks_a[0]}};
  b.examples = {{"rock_b", rocks_b[0]}, {"rock_c", rocks_b[1]}};
  const std::string html = compare_report_html(a, b, c, {"a note"});
  CHECK(html.find("first&lt;set&gt;") != std::string::npos);
  CHECK(html.find("The seed's check") != std::string::npos);
  CHECK(html.find("a note") != std::string::npos);
  CHECK(html.find("rock_c") != std::string::npos);
  CHECK(html.find(c.filter.text().substr(0, 30)) != std::string::npos);
  // Two plots per statistic, all inline; no external resources.
  size_t svgs = 0;
  for (size_t at = html.find("<svg"); at != std::string::npos; at = html.find("<svg", at + 1)) ++svgs;
  CHECK(svgs == 2 * c.statistics.size() + 3);
  CHECK(html.find("src=\"http") == std::string::npos);
  CHECK(html.find("<link") == std::string::npos);
}
