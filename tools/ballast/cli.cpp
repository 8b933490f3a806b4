#include "cli.h"

#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <sstream>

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
        if (i + 1 >= argv.size()) throw CliError("--" + key + ": missing value");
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
  auto it = values_.find(name);
  if (it == values_.end()) return std::nullopt;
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

void Args::finish() const {
  for (const auto& [k, v] : values_)
    if (!read_.count(k)) throw CliError("unknown option --" + k + " (see --help)");
  for (const auto& k : given_flags_)
    if (!read_.count(k)) throw CliError("unknown option --" + k + " (see --help)");
}

void require_output_dir(const std::string& path) {
  std::error_code ec;
  const auto st = std::filesystem::status(path, ec);
  if (std::filesystem::exists(st) && !std::filesystem::is_directory(st))
    throw CliError("--out " + path + ": exists and is not a folder (expected a folder to write into)");
}

double parse_number(const std::string& text, const std::string& what) {
  const char* begin = text.c_str();
  char* end = nullptr;
  errno = 0;
  const double x = std::strtod(begin, &end);
  if (text.empty() || end != begin + text.size() || errno == ERANGE || !std::isfinite(x))
    throw CliError(what + ": expected a finite number, got '" + text + "'");
  return x;
}

long parse_integer(const std::string& text, const std::string& what) {
  long x = 0;
  const auto [ptr, ec] = std::from_chars(text.data(), text.data() + text.size(), x);
  if (text.empty() || ec != std::errc() || ptr != text.data() + text.size())
    throw CliError(what + ": expected an integer, got '" + text + "'");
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
