#include "ballast/shape/report/plot.h"

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>

#include "ballast/shape/io/atomic_file.h"
#include "ballast/shape/io/number_text.h"

extern char** environ;

namespace ballast::report {
namespace fs = std::filesystem;

std::string find_gnuplot() {
  const char* path = std::getenv("PATH");
  std::stringstream dirs(path ? path : "/usr/bin:/bin");
  std::string dir;
  while (std::getline(dirs, dir, ':')) {
    if (dir.empty()) continue;
    const fs::path candidate = fs::path(dir) / "gnuplot";
    if (::access(candidate.c_str(), X_OK) == 0) return candidate.string();
  }
  return {};
}

namespace {

std::string quoted(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    if (c == '\n' || c == '\r') c = ' ';
    out += c;
  }
  return out + "\"";
}

const char* style_words(Series::Style s) {
  switch (s) {
    case Series::Style::lines:
      return "lines";
    case Series::Style::steps:
      return "steps";
    case Series::Style::points:
      return "points";
    case Series::Style::linespoints:
      return "linespoints";
    case Series::Style::boxes:
      return "boxes";
  }
  return "lines";
}

// Gives every id of one plot's SVG a prefix, and every reference to it, so several plots can share
// one HTML page (gnuplot names its point symbols gpPt0.. in every file).
std::string prefix_ids(const std::string& svg, const std::string& prefix) {
  std::string out;
  out.reserve(svg.size() + 1024);
  for (size_t i = 0; i < svg.size();) {
    auto starts = [&](const char* s) { return svg.compare(i, std::char_traits<char>::length(s), s) == 0; };
    if (starts("id='") || starts("id=\"")) {
      out.append(svg, i, 4);
      out += prefix;
      i += 4;
    } else if (starts("href='#") || starts("href=\"#")) {
      out.append(svg, i, 7);
      out += prefix;
      i += 7;
    } else if (starts("url(#")) {
      out.append(svg, i, 5);
      out += prefix;
      i += 5;
    } else {
      out += svg[i++];
    }
  }
  return out;
}

void write_script(std::ostream& gp, const Plot& p, const std::string& output, int index) {
  gp << "reset\n";
  gp << "set terminal svg size " << p.width_px << "," << p.height_px
     << " font 'sans,11' background '#ffffff' noenhanced\n";
  gp << "set output " << quoted(output) << "\n";
  if (!p.title.empty()) gp << "set title " << quoted(p.title) << "\n";
  gp << "set xlabel " << quoted(p.xlabel) << "\nset ylabel " << quoted(p.ylabel) << "\n";
  gp << "set grid lc rgb '#d0d0d0'\nset border lc rgb '#404040'\n";
  gp << (p.key == "off" ? std::string("unset key\n") : "set key " + p.key + " opaque box lc rgb '#c0c0c0'\n");
  if (p.log_x) gp << "set logscale x\n";
  if (p.log_y) gp << "set logscale y\n";
  if (p.x_range)
    gp << "set xrange [" << io::exact_decimal(p.x_range->first) << ":" << io::exact_decimal(p.x_range->second) << "]\n";
  if (p.y_range)
    gp << "set yrange [" << io::exact_decimal(p.y_range->first) << ":" << io::exact_decimal(p.y_range->second) << "]\n";
  std::vector<std::string> terms;
  for (size_t s = 0; s < p.series.size(); ++s) {
    const Series& se = p.series[s];
    if (se.x.size() != se.y.size())
      throw PlotError("plot '" + p.title + "': series '" + se.title + "' has " + std::to_string(se.x.size()) +
                      " x and " + std::to_string(se.y.size()) + " y values");
    const bool widths = se.style == Series::Style::boxes && !se.width.empty();
    if (widths && se.width.size() != se.x.size()) throw PlotError("plot '" + p.title + "': box widths do not match x");
    std::vector<size_t> keep;
    for (size_t i = 0; i < se.x.size(); ++i)
      if (std::isfinite(se.x[i]) && std::isfinite(se.y[i]) && (!p.log_x || se.x[i] > 0) && (!p.log_y || se.y[i] > 0))
        keep.push_back(i);
    if (keep.empty()) continue;
    const std::string block = "$d" + std::to_string(index) + "_" + std::to_string(s);
    gp << block << " << EOD\n";
    for (size_t i : keep) {
      gp << io::exact_decimal(se.x[i]) << ' ' << io::exact_decimal(se.y[i]);
      if (widths) gp << ' ' << io::exact_decimal(se.width[i]);
      gp << '\n';
    }
    gp << "EOD\n";
    std::ostringstream t;
    t << block << " using 1:2" << (widths ? ":3" : "") << " with " << style_words(se.style);
    if (!se.color.empty()) t << " lc rgb " << quoted(se.color);
    if (se.style == Series::Style::boxes) {
      char fill[64];
      std::snprintf(fill, sizeof fill, " fs transparent solid %.2f border", se.fill_opacity);
      t << fill;
    } else {
      t << " lw " << se.line_width;
    }
    if (se.style == Series::Style::points || se.style == Series::Style::linespoints)
      t << " pt " << se.point_type << " ps 0.6";
    t << " title " << quoted(se.title);
    terms.push_back(t.str());
  }
  if (terms.empty()) {
    gp << "set label 1 'no data' at graph 0.5, graph 0.5 center\nunset key\n";
    gp << "plot [0:1][0:1] NaN notitle\n";
  } else {
    gp << "plot ";
    for (size_t i = 0; i < terms.size(); ++i) gp << (i ? ", \\\n     " : "") << terms[i];
    gp << "\n";
  }
  gp << "unset output\n";
}

struct TempDir {
  fs::path path;
  TempDir() {
    std::string tmpl = (fs::temp_directory_path() / "ballast-plot-XXXXXX").string();
    if (!::mkdtemp(tmpl.data()))
      throw PlotError("plot: cannot create a temporary directory in " + fs::temp_directory_path().string());
    path = tmpl;
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path, ec);
  }
};

}  // namespace

std::vector<std::string> render_svgs(const std::vector<Plot>& plots) {
  if (plots.empty()) return {};
  const std::string gnuplot = find_gnuplot();
  if (gnuplot.empty())
    throw PlotError("gnuplot not found on PATH: install the Debian package gnuplot-nox (apt-get install gnuplot-nox)");
  TempDir dir;
  const fs::path script = dir.path / "plots.gp", log = dir.path / "gnuplot.log";
  {
    std::ofstream gp(script);
    for (size_t i = 0; i < plots.size(); ++i)
      write_script(gp, plots[i], (dir.path / ("plot" + std::to_string(i) + ".svg")).string(), static_cast<int>(i));
    if (!gp) throw PlotError("plot: cannot write " + script.string());
  }
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 1, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0600);
  posix_spawn_file_actions_adddup2(&actions, 1, 2);
  posix_spawn_file_actions_addopen(&actions, 0, "/dev/null", O_RDONLY, 0);
  std::string arg0 = gnuplot, arg1 = script.string();
  char* argv[] = {arg0.data(), arg1.data(), nullptr};
  pid_t pid = 0;
  const int rc = posix_spawn(&pid, gnuplot.c_str(), &actions, nullptr, argv, environ);
  posix_spawn_file_actions_destroy(&actions);
  if (rc != 0) throw PlotError("plot: cannot run " + gnuplot + ": " + std::strerror(rc));
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  std::string log_text;
  try {
    log_text = io::read_file(log.string());
  } catch (const std::exception&) {
  }
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    std::string first;
    std::stringstream ls(log_text);
    for (std::string line; std::getline(ls, line);)
      if (line.find_first_not_of(" \t^") != std::string::npos) first = line;  // the last non-empty line names the error
    throw PlotError("plot: gnuplot failed: " +
                    (first.empty() ? std::string("exit status ") + std::to_string(status) : first));
  }
  std::vector<std::string> out;
  static int counter = 0;
  for (size_t i = 0; i < plots.size(); ++i) {
    std::string svg = io::read_file((dir.path / ("plot" + std::to_string(i) + ".svg")).string());
    const size_t at = svg.find("<svg");
    if (at == std::string::npos) throw PlotError("plot: gnuplot wrote no SVG for '" + plots[i].title + "'");
    svg.erase(0, at);
    out.push_back(prefix_ids(svg, "p" + std::to_string(++counter) + "_"));
  }
  return out;
}

std::string render_svg(const Plot& plot) { return render_svgs({plot}).front(); }

std::vector<double> common_bin_edges(std::span<const double> a, std::span<const double> b, int max_bins) {
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  bool integers = true;
  size_t n = 0;
  for (auto s : {a, b})
    for (double x : s) {
      if (!std::isfinite(x)) continue;
      lo = std::min(lo, x), hi = std::max(hi, x);
      integers = integers && x == std::round(x);
      ++n;
    }
  if (n == 0) return {0.0, 1.0};
  max_bins = std::max(max_bins, 1);
  std::vector<double> edges;
  if (integers && hi - lo + 1 <= max_bins) {
    for (double k = lo; k <= hi + 1; k += 1.0) edges.push_back(k - 0.5);
    return edges;
  }
  if (integers) {  // whole numbers per bin, bins centred on integers
    const double w = std::ceil((hi - lo + 1) / max_bins);
    for (double e = lo - 0.5; e < hi + 0.5 + w; e += w) edges.push_back(e);
    return edges;
  }
  if (hi == lo) lo -= 0.5 * std::max(1.0, std::abs(lo) * 0.01), hi = 2 * hi - lo;
  const size_t smaller = std::max<size_t>(1, std::min(a.size(), b.size()));
  const int bins = std::clamp(static_cast<int>(std::ceil(2.0 * std::cbrt(static_cast<double>(smaller)))), 5, max_bins);
  for (int i = 0; i <= bins; ++i) edges.push_back(lo + (hi - lo) * i / bins);
  return edges;
}

Series histogram_series(std::span<const double> values, std::span<const double> edges, const std::string& title,
                        const std::string& color, double scale) {
  Series s;
  s.title = title;
  s.color = color;
  s.style = Series::Style::boxes;
  if (edges.size() < 2) return s;
  const size_t bins = edges.size() - 1;
  std::vector<double> counts(bins, 0.0);
  double total = 0.0;
  for (double x : values) {
    if (!std::isfinite(x) || x < edges.front() || x > edges.back()) continue;
    const size_t k = std::min<size_t>(bins - 1, std::upper_bound(edges.begin(), edges.end(), x) - edges.begin() - 1);
    counts[k] += 1.0;
    total += 1.0;
  }
  for (size_t k = 0; k < bins; ++k) {
    const double w = (edges[k + 1] - edges[k]) * scale;
    s.x.push_back(0.5 * (edges[k] + edges[k + 1]) * scale);
    s.y.push_back(total > 0 ? counts[k] / (total * w) : 0.0);
    s.width.push_back(w);
  }
  return s;
}

Series ecdf_series(std::span<const double> values, const std::string& title, const std::string& color, double scale,
                   size_t max_points) {
  Series s;
  s.title = title;
  s.color = color;
  s.style = Series::Style::steps;
  std::vector<double> v;
  for (double x : values)
    if (std::isfinite(x)) v.push_back(x * scale);
  if (v.empty()) return s;
  std::sort(v.begin(), v.end());
  const double n = static_cast<double>(v.size());
  std::vector<size_t> last;  // index of the last copy of each distinct value
  for (size_t i = 0; i < v.size(); ++i)
    if (i + 1 == v.size() || v[i + 1] != v[i]) last.push_back(i);
  s.x.push_back(v.front());
  s.y.push_back(0.0);
  const size_t keep = std::max<size_t>(2, max_points);
  for (size_t k = 0; k < last.size(); ++k) {
    if (last.size() > keep && k + 1 != last.size() && (k * keep) / last.size() == ((k + 1) * keep) / last.size())
      continue;
    s.x.push_back(v[last[k]]);
    s.y.push_back(static_cast<double>(last[k] + 1) / n);
  }
  return s;
}

}  // namespace ballast::report
