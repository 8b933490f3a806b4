#include "cli.h"

#include <charconv>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <sstream>
#include <limits>

namespace ballast::cli {

Args::Args(std::vector<std::string> argv, std::set<std::string> flags) {
  for (size_t i = 0; i < argv.size(); ++i) {
    const std::string& a = argv[i];
    if (a == "--help" || a == "-h") {
      help_ = true;
      continue;
    }
    if (a.size() > 2 && a.rfind("--", 0) == 0) {
      std::string key = a.substr(2), val;
      const auto eq = key.find('=');
      const bool inline_value = eq != std::string::npos;
      if (inline_value) {
        val = key.substr(eq + 1);
        key = key.substr(0, eq);
      }
      if (flags.count(key)) {
        if (inline_value) throw CliError("--" + key + " takes no value");
        given_flags_.insert(key);
        continue;
      }
      if (!inline_value) {
        const bool next_is_option = i + 1 < argv.size() && argv[i + 1].size() > 2 && argv[i + 1].rfind("--", 0) == 0;
        if (i + 1 >= argv.size() || next_is_option) {
          without_value_.insert(key);
          continue;
        }
        val = argv[++i];
      }
      if (values_.count(key)) throw CliError("--" + key + " given twice");
      values_[key] = val;
    } else {
      positionals_.push_back(a);
    }
  }
}

bool Args::flag(const std::string& name) {
  read_.insert(name);
  return given_flags_.count(name) > 0;
}

std::optional<std::string> Args::value(const std::string& name) {
  read_.insert(name);
  if (without_value_.count(name)) throw CliError("--" + name + ": missing value");
  auto it = values_.find(name);
  if (it == values_.end()) return std::nullopt;
  // An empty value ("--units ''") is a mistake, never a way to ask for the default.
  if (it->second.empty()) throw CliError("--" + name + ": expected a value, got ''");
  return it->second;
}

std::string Args::value_or(const std::string& name, const std::string& fallback) {
  return value(name).value_or(fallback);
}

std::string Args::required(const std::string& name) {
  auto v = value(name);
  if (!v || v->empty()) throw CliError("--" + name + " is required");
  return *v;
}

double Args::number(const std::string& name, double fallback) {
  auto v = value(name);
  return v ? parse_number(*v, "--" + name) : fallback;
}

long Args::integer(const std::string& name, long fallback) {
  auto v = value(name);
  return v ? parse_integer(*v, "--" + name) : fallback;
}

long Args::integer_in(const std::string& name, long fallback, long lo, long hi) {
  auto v = value(name);
  return v ? parse_integer_in(*v, "--" + name, lo, hi) : fallback;
}

std::uint64_t Args::seed(const std::string& name, std::uint64_t fallback) {
  auto v = value(name);
  if (!v) return fallback;
  std::uint64_t x = 0;
  const auto [ptr, ec] = std::from_chars(v->data(), v->data() + v->size(), x);
  if (v->empty() || ec != std::errc() || ptr != v->data() + v->size())
    throw CliError("--" + name + ": expected an integer from 0 to 18446744073709551615, got '" + *v + "'");
  return x;
}

void Args::finish() const {
  for (const auto& k : without_value_)
    if (!read_.count(k)) throw CliError("unknown option --" + k + " (see --help)");
  for (const auto& [k, v] : values_)
    if (!read_.count(k)) throw CliError("unknown option --" + k + " (see --help)");
  for (const auto& k : given_flags_)
    if (!read_.count(k)) throw CliError("unknown option --" + k + " (see --help)");
}

double parse_number(const std::string& text, const std::string& what) {
  // Decimal notation only (from_chars, not strtod): no hexadecimal ('0x10'), no leading blanks, no
  // 'inf' or 'nan', nothing out of a double's range; a leading '+' is allowed.
  const char* begin = text.data() + (text.starts_with('+') ? 1 : 0);
  const char* end = text.data() + text.size();
  double x = 0.0;
  const auto [ptr, ec] = std::from_chars(begin, end, x, std::chars_format::general);
  if (begin == end || ec != std::errc() || ptr != end || !std::isfinite(x) || (text.starts_with('+') && *begin == '-'))
    throw CliError(what + ": expected a finite number in decimal notation, got '" + text + "'");
  return x;
}

long parse_integer(const std::string& text, const std::string& what) {
  return parse_integer_in(text, what, std::numeric_limits<long>::min(), std::numeric_limits<long>::max());
}

long parse_integer_in(const std::string& text, const std::string& what, long lo, long hi) {
  long x = 0;
  const auto [ptr, ec] = std::from_chars(text.data(), text.data() + text.size(), x);
  const bool whole = !text.empty() && ptr == text.data() + text.size();
  const std::string range = "from " + std::to_string(lo) + " to " + std::to_string(hi);
  if (whole && ec == std::errc::result_out_of_range)
    throw CliError(what + ": expected an integer " + range + ", got '" + text + "' (out of range)");
  if (!whole || ec != std::errc()) throw CliError(what + ": expected an integer, got '" + text + "'");
  if (x < lo || x > hi) throw CliError(what + ": expected an integer " + range + ", got " + text);
  return x;
}

std::vector<double> parse_forces(const std::string& text, const std::string& what) {
  std::vector<double> out;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) {
    double scale = 0.0;
    std::string num = item;
    if (num.size() > 2 && (num.ends_with("kN") || num.ends_with("kn"))) {
      scale = 1e3;
      num.resize(num.size() - 2);
    } else if (num.size() > 2 && (num.ends_with("MN") || num.ends_with("mn"))) {
      scale = 1e6;
      num.resize(num.size() - 2);
    } else if (num.size() > 1 && (num.ends_with("N") || num.ends_with("n"))) {
      scale = 1.0;
      num.resize(num.size() - 1);
    }
    if (scale == 0.0)
      throw CliError(what + ": give each force with its unit, like 30kN or 30000N, got '" + item + "'");
    const double v = parse_number(num, what);
    if (!(v > 0.0)) throw CliError(what + ": expected positive forces like 30kN,60kN, got '" + item + "'");
    out.push_back(v * scale);
  }
  if (out.empty()) throw CliError(what + ": expected a list of forces like 30kN,60kN");
  return out;
}

}  // namespace ballast::cli
