// Option parsers shared by the commands that drive the Voronoi generator (generate, make-scans).
#pragma once
#include <string>
#include <utility>

#include "../cli.h"

namespace ballast::cli {

// "A/B" -> (A, B); `expected` is the whole message for anything else.
inline std::pair<double, double> parse_slash_pair(const std::string& text, const std::string& expected) {
  const auto slash = text.find('/');
  if (text.empty() || slash == std::string::npos) throw CliError(expected);
  try {
    return {parse_number(text.substr(0, slash), expected), parse_number(text.substr(slash + 1), expected)};
  } catch (const CliError&) {
    throw CliError(expected);
  }
}

// "22/32" (mm) -> metres; one clear line for an empty, malformed or inverted interval.
inline std::pair<double, double> parse_grading_m(const std::string& text) {
  const std::string expected =
      "--grading: expected LOWER/UPPER sieve sizes in mm with 0 < LOWER < UPPER (e.g. 22/32), got '" + text + "'";
  const auto [lo, hi] = parse_slash_pair(text, expected);
  if (!(lo > 0.0 && lo < hi)) throw CliError(expected);
  return {lo * 1e-3, hi * 1e-3};
}

// "0.05/0.2" (fractions of r_eq) -> (lo, hi), 0 < lo <= hi < 1.
inline std::pair<double, double> parse_chip_depth(const std::string& text) {
  const std::string expected =
      "--chip-depth: expected LO/HI fractions of r_eq with 0 < LO <= HI < 1 (e.g. 0.05/0.2), got '" + text + "'";
  const auto [lo, hi] = parse_slash_pair(text, expected);
  if (!(lo > 0.0 && lo <= hi && hi < 1.0)) throw CliError(expected);
  return {lo, hi};
}

}  // namespace ballast::cli
