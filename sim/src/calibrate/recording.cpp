// Reading a laboratory recording (recording.h).
#include "ballast/sim/calibrate/recording.h"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "ballast/shape/io/input_file.h"
#include "ballast/shape/io/io_error.h"
#include "ballast/sim/sim_error.h"

namespace ballast::sim {
namespace {

constexpr std::uintmax_t kMaxRecordingBytes = 512ull << 20;  // a press's CSV is kilobytes to megabytes

std::string lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

std::string trim(const std::string& s) {
  size_t a = 0, b = s.size();
  while (a < b && std::isspace(static_cast<unsigned char>(s[a]))) ++a;
  while (b > a && std::isspace(static_cast<unsigned char>(s[b - 1]))) --b;
  std::string t = s.substr(a, b - a);
  if (t.size() >= 2 && t.front() == '"' && t.back() == '"') t = t.substr(1, t.size() - 2);
  return t;
}

std::vector<std::string> split(const std::string& line, char delimiter) {
  std::vector<std::string> out;
  std::string cell;
  std::stringstream ss(line);
  while (std::getline(ss, cell, delimiter)) out.push_back(trim(cell));
  if (!line.empty() && line.back() == delimiter) out.push_back("");
  return out;
}

struct Line {
  int number;
  std::string text;
};

std::vector<Line> data_lines(const std::string& path) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const auto st = fs::status(path, ec);
  if (ec || !fs::exists(st)) throw InputError(path + ": no such file");
  if (!fs::is_regular_file(st)) throw InputError(path + ": not a regular file (expected a CSV recording)");
  if (fs::file_size(path, ec) > kMaxRecordingBytes)
    throw InputError(path + ": larger than 512 MB; expected a recording of a compression test (CSV)");
  std::string bytes;
  try {
    bytes = io::read_input_file(path);  // refuses a file swapped for a FIFO or grown past the limit meanwhile
  } catch (const io::IoError& e) {
    throw InputError(e.what());
  }
  std::istringstream in(bytes);
  std::vector<Line> out;
  std::string text;
  int n = 0;
  while (std::getline(in, text)) {
    ++n;
    if (!text.empty() && text.back() == '\r') text.pop_back();
    if (n == 1 && text.rfind("\xEF\xBB\xBF", 0) == 0) text = text.substr(3);  // UTF-8 byte-order mark
    if (text.find('\0') != std::string::npos) throw InputError(path + ":" + std::to_string(n) + ": binary data (expected CSV text)");
    const std::string t = trim(text);
    if (t.empty() || t[0] == '#') continue;
    out.push_back({n, text});
  }
  return out;
}

// A column name's quantity and unit: "displacement [mm]", "Displacement (mm)", "displacement_mm",
// "Force kN", "force_N", "time [s]".
struct Column {
  std::string quantity;  // displacement | force | time | phase | "" (ignored)
  std::string unit;      // as written, lower case
  double scale = 1.0;    // to SI
};

const std::map<std::string, std::pair<std::string, double>>& units() {
  static const std::map<std::string, std::pair<std::string, double>> u{
      {"m", {"length", 1.0}},      {"cm", {"length", 1e-2}},   {"mm", {"length", 1e-3}},  {"um", {"length", 1e-6}},
      {"µm", {"length", 1e-6}},    {"μm", {"length", 1e-6}},   {"n", {"force", 1.0}},     {"kn", {"force", 1e3}},
      {"mn", {"force", 1e6}},      {"s", {"time", 1.0}},       {"sec", {"time", 1.0}},    {"ms", {"time", 1e-3}},
      {"min", {"time", 60.0}}};
  return u;
}

Column parse_column(const std::string& raw, const std::string& where) {
  std::string name = lower(trim(raw)), unit;
  auto take_bracket = [&](char open, char close) {
    const auto a = name.rfind(open), b = name.rfind(close);
    if (a != std::string::npos && b != std::string::npos && b > a) {
      unit = trim(name.substr(a + 1, b - a - 1));
      name = trim(name.substr(0, a));
      return true;
    }
    return false;
  };
  if (!take_bracket('[', ']') && !take_bracket('(', ')')) {
    for (char sep : {'_', ' ', '/'}) {
      const auto p = name.rfind(sep);
      if (p != std::string::npos && units().count(trim(name.substr(p + 1)))) {
        unit = trim(name.substr(p + 1));
        name = trim(name.substr(0, p));
        break;
      }
    }
  }
  Column c;
  auto has = [&](const char* w) { return name.find(w) != std::string::npos; };
  if (has("phase") || has("branch"))
    c.quantity = "phase";
  else if (has("time") || name == "t")
    c.quantity = "time";
  else if (has("displacement") || has("disp") || has("travel") || has("stroke") || has("position") || has("crosshead") ||
           has("deformation") || has("extension") || has("deflection"))
    c.quantity = "displacement";
  else if (has("force") || has("load"))
    c.quantity = "force";
  c.unit = unit;
  if (c.quantity == "displacement" || c.quantity == "force" || c.quantity == "time") {
    const auto it = units().find(unit);
    const std::string kind = c.quantity == "displacement" ? "length" : c.quantity;
    if (unit.empty())
      throw InputError(where + ": column '" + trim(raw) + "' has no unit (write it like '" + c.quantity +
                       (kind == "length" ? " [mm]'" : kind == "force" ? " [kN]'" : " [s]'") + ")");
    if (it == units().end() || it->second.first != kind)
      throw InputError(where + ": column '" + trim(raw) + "': unit '" + unit + "' cannot be read as a " + kind +
                       (kind == "length" ? " (m, cm, mm, um)" : kind == "force" ? " (N, kN, MN)" : " (s, ms, min)"));
    c.scale = it->second.second;
  }
  return c;
}

double parse_cell(std::string cell, bool decimal_comma, const std::string& where, const std::string& column) {
  if (decimal_comma) std::replace(cell.begin(), cell.end(), ',', '.');
  const char* b = cell.c_str();
  char* e = nullptr;
  errno = 0;
  const double v = std::strtod(b, &e);
  if (cell.empty() || e != b + cell.size() || errno == ERANGE || !std::isfinite(v))
    throw InputError(where + ": column '" + column + "': expected a number, got '" + cell + "'");
  return v;
}

char detect_delimiter(const std::string& header) {
  if (header.find('\t') != std::string::npos) return '\t';
  if (header.find(';') != std::string::npos) return ';';
  return ',';
}

double robust_sd_of_second_differences(const std::vector<double>& x) {
  if (x.size() < 5) return 0.0;
  std::vector<double> e;
  for (size_t i = 1; i + 1 < x.size(); ++i) e.push_back(std::abs(x[i + 1] - 2.0 * x[i] + x[i - 1]));
  std::nth_element(e.begin(), e.begin() + e.size() / 2, e.end());
  return 1.4826 * e[e.size() / 2] / std::sqrt(6.0);
}

}  // namespace

Recording read_recording(const std::string& path) {
  const auto lines = data_lines(path);
  if (lines.empty()) throw InputError(path + ": no header row (expected e.g. 'displacement [mm],force [kN]')");
  Recording r;
  r.path = path;
  r.delimiter = detect_delimiter(lines[0].text);
  r.decimal_comma = r.delimiter == ';';
  const std::string hwhere = path + ":" + std::to_string(lines[0].number);
  const auto names = split(lines[0].text, r.delimiter);
  std::vector<Column> cols;
  int id = -1, ifo = -1, it = -1, ip = -1;
  for (size_t k = 0; k < names.size(); ++k) {
    cols.push_back(parse_column(names[k], hwhere));
    const std::string& q = cols.back().quantity;
    int* slot = q == "displacement" ? &id : q == "force" ? &ifo : q == "time" ? &it : q == "phase" ? &ip : nullptr;
    if (!slot) continue;
    if (*slot >= 0) throw InputError(hwhere + ": two " + q + " columns ('" + names[*slot] + "' and '" + names[k] + "')");
    *slot = static_cast<int>(k);
  }
  if (id < 0 || ifo < 0) {
    const bool numeric_header = !names.empty() && std::strtod(names[0].c_str(), nullptr) != 0.0;
    throw InputError(hwhere + ": " +
                     (numeric_header ? std::string("no header row; the first line holds numbers") : "no " + std::string(id < 0 ? "displacement" : "force") + " column") +
                     " (expected a header like 'time [s],displacement [mm],force [kN]')");
  }
  r.displacement_unit = cols[id].unit;
  r.force_unit = cols[ifo].unit;
  if (it >= 0) r.time_unit = cols[it].unit;
  r.phase_column = ip >= 0;
  for (size_t l = 1; l < lines.size(); ++l) {
    const std::string where = path + ":" + std::to_string(lines[l].number);
    const auto cells = split(lines[l].text, r.delimiter);
    if (cells.size() != names.size())
      throw InputError(where + ": " + std::to_string(cells.size()) + " fields, expected " + std::to_string(names.size()) +
                       " as in the header");
    RecordedSample s;
    s.displacement_m = cols[id].scale * parse_cell(cells[id], r.decimal_comma, where, names[id]);
    s.force_N = cols[ifo].scale * parse_cell(cells[ifo], r.decimal_comma, where, names[ifo]);
    s.time_s = it >= 0 ? cols[it].scale * parse_cell(cells[it], r.decimal_comma, where, names[it]) : std::nan("");
    if (ip >= 0) {
      const std::string p = lower(cells[ip]);
      if (p == "unload" || p == "unloading" || p == "u")
        s.unloading = true;
      else if (!(p == "load" || p == "loading" || p == "l" || p == "hold"))
        throw InputError(where + ": column '" + names[ip] + "': expected load, hold or unload, got '" + cells[ip] + "'");
    }
    if (it >= 0 && !r.samples.empty() && s.time_s < r.samples.back().time_s)
      throw InputError(where + ": time goes back (" + cells[it] + " after a later time): rows must be in time order");
    r.samples.push_back(s);
  }
  if (r.samples.size() < 10) throw InputError(path + ": " + std::to_string(r.samples.size()) + " data rows; expected a whole test (at least 10)");
  // Compression positive: flip a recording whose largest force is negative.
  auto& S = r.samples;
  size_t imax = 0, imin = 0;
  for (size_t i = 0; i < S.size(); ++i) {
    if (S[i].force_N > S[imax].force_N) imax = i;
    if (S[i].force_N < S[imin].force_N) imin = i;
  }
  if (-S[imin].force_N > S[imax].force_N) {
    r.flipped_force = true;
    for (auto& s : S) s.force_N = -s.force_N;
    imax = imin;
  }
  if (!(S[imax].force_N > 0.0)) throw InputError(path + ": no compressive force (every force is zero)");
  // Displacement increasing while loading: flip if it decreased from the start to the peak.
  if (S[imax].displacement_m < S.front().displacement_m) {
    r.flipped_displacement = true;
    for (auto& s : S) s.displacement_m = -s.displacement_m;
  }
  r.peak_index = imax;
  r.peak_force_N = S[imax].force_N;
  if (!r.phase_column) {
    // The reversal: the largest displacement from the peak on; the samples after it unload.
    size_t irev = imax;
    for (size_t i = imax; i < S.size(); ++i)
      if (S[i].displacement_m > S[irev].displacement_m) irev = i;
    for (size_t i = irev + 1; i < S.size(); ++i) S[i].unloading = true;
  }
  size_t unloading = 0;
  double lowest = r.peak_force_N;
  for (const auto& s : S)
    if (s.unloading) {
      ++unloading;
      lowest = std::min(lowest, s.force_N);
    }
  if (unloading < 3 || lowest > 0.5 * r.peak_force_N)
    throw InputError(path + ": no unloading branch (after the peak of " + std::to_string(r.peak_force_N / 1000.0) +
                     " kN the displacement never reverses with the force falling below half of it); expected a load-unload test");
  std::vector<double> f, d;
  for (const auto& s : S)
    if (!s.unloading) {
      f.push_back(s.force_N);
      d.push_back(s.displacement_m);
    }
  r.force_noise_N = robust_sd_of_second_differences(f);
  r.displacement_noise_m = robust_sd_of_second_differences(d);
  return r;
}

std::optional<double> loading_speed_m_s(const Recording& r) {
  if (r.samples.empty() || r.peak_index >= r.samples.size()) return std::nullopt;
  const RecordedSample &a = r.samples.front(), &b = r.samples[r.peak_index];
  const double dt = b.time_s - a.time_s, dd = b.displacement_m - a.displacement_m;
  if (!(std::isfinite(dt) && dt > 0.0 && dd > 0.0)) return std::nullopt;
  return dd / dt;
}

RecordedPsd read_recording_psd(const std::string& path) {
  const auto lines = data_lines(path);
  if (lines.empty()) throw InputError(path + ": no header row (expected 'sieve [mm],passing before [%],passing after [%]')");
  const char delim = detect_delimiter(lines[0].text);
  const std::string hwhere = path + ":" + std::to_string(lines[0].number);
  const auto names = split(lines[0].text, delim);
  int is = -1, ib = -1, ia = -1;
  for (size_t k = 0; k < names.size(); ++k) {
    const std::string n = lower(names[k]);
    if (n.find("sieve") != std::string::npos || n.find("aperture") != std::string::npos || n.find("size") != std::string::npos)
      is = static_cast<int>(k);
    else if (n.find("before") != std::string::npos || n.find("initial") != std::string::npos)
      ib = static_cast<int>(k);
    else if (n.find("after") != std::string::npos || n.find("final") != std::string::npos || n.find("passing") != std::string::npos)
      ia = static_cast<int>(k);
  }
  if (is < 0 || ia < 0) throw InputError(hwhere + ": expected a sieve size column (mm) and a '% passing after' column");
  RecordedPsd p;
  for (size_t l = 1; l < lines.size(); ++l) {
    const std::string where = path + ":" + std::to_string(lines[l].number);
    const auto cells = split(lines[l].text, delim);
    if (cells.size() != names.size()) throw InputError(where + ": " + std::to_string(cells.size()) + " fields, expected " + std::to_string(names.size()));
    const bool comma = delim == ';';
    p.sieve_mm.push_back(parse_cell(cells[is], comma, where, names[is]));
    p.passing_after_percent.push_back(parse_cell(cells[ia], comma, where, names[ia]));
    if (ib >= 0) p.passing_before_percent.push_back(parse_cell(cells[ib], comma, where, names[ib]));
    const double a = p.passing_after_percent.back();
    if (!(a >= 0.0 && a <= 100.0)) throw InputError(where + ": passing " + cells[ia] + " %: expected 0 to 100");
  }
  if (p.sieve_mm.empty()) throw InputError(path + ": no sieve rows");
  return p;
}

}  // namespace ballast::sim
