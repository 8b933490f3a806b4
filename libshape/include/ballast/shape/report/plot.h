// Plots as SVG by gnuplot (Debian package gnuplot-nox), run as a subprocess on a temporary script;
// the SVG text comes back ready to inline in an HTML page (XML prolog dropped, element ids made
// unique per plot). General enough for every report of the project: lines, steps, points, lines
// with points, and boxes (histograms), labelled axes with units, log axes, fixed ranges.
// Errors: PlotError, one line; when gnuplot is missing it names the package to install.
#pragma once
#include <optional>
#include <span>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace ballast::report {

class PlotError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct Series {
  enum class Style { lines, steps, points, linespoints, boxes };
  std::string title;
  std::vector<double> x, y;
  std::vector<double> width;  // boxes only: the box width at each x (empty: gnuplot's automatic width)
  Style style = Style::lines;
  std::string color;  // "#rrggbb"; empty: gnuplot's sequence
  double line_width = 1.5;
  int point_type = 7;          // gnuplot point type (7: filled circle)
  double fill_opacity = 0.35;  // boxes only
};

struct Plot {
  std::string title, xlabel, ylabel;  // labels should carry the unit: "flatness S/I (-)", "force (kN)"
  std::vector<Series> series;
  int width_px = 520, height_px = 320;
  bool log_x = false, log_y = false;
  std::optional<std::pair<double, double>> x_range, y_range;
  std::string key = "top left";  // gnuplot "set key" position words, or "off"
};

// The path of gnuplot on PATH, or empty.
std::string find_gnuplot();
// One SVG element per plot, in order, from a single gnuplot run.
std::vector<std::string> render_svgs(const std::vector<Plot>& plots);
std::string render_svg(const Plot& plot);

// Helpers for distributions.
// Equal-width bin edges covering both samples (integers: one bin per integer value when the range
// allows, centred on it). At most max_bins bins.
std::vector<double> common_bin_edges(std::span<const double> a, std::span<const double> b, int max_bins = 30);
// Histogram as boxes, normalised to a probability density (area 1) so that sets of different sizes overlay.
Series histogram_series(std::span<const double> values, std::span<const double> edges, const std::string& title,
                        const std::string& color, double scale = 1.0);
// Empirical CDF as a step curve, thinned to at most max_points points (exact at the kept ones).
Series ecdf_series(std::span<const double> values, const std::string& title, const std::string& color,
                   double scale = 1.0, size_t max_points = 800);

}  // namespace ballast::report
