#include "ballast/shape/io/number_text.h"

#include <charconv>

namespace ballast::io {

std::string exact_decimal(double x) {
  char buffer[32];  // the shortest round-trip form of a double needs at most 24 characters
  auto [end, ec] = std::to_chars(buffer, buffer + sizeof buffer, x);
  return std::string(buffer, end);
}

void write_exact(std::ostream& out, double x) { out << exact_decimal(x); }

void write_exact(std::ostream& out, const Vec3& v, char separator) {
  out << exact_decimal(v.x()) << separator << exact_decimal(v.y()) << separator << exact_decimal(v.z());
}

namespace {
// from_chars rejects a leading '+', which C's strtod and every exporter we read from may write.
std::string_view without_plus(std::string_view token) {
  if (token.size() > 1 && token[0] == '+' && token[1] != '-') token.remove_prefix(1);
  return token;
}
}  // namespace

std::optional<double> parse_double(std::string_view token) {
  token = without_plus(token);
  double x = 0.0;
  auto [end, ec] = std::from_chars(token.data(), token.data() + token.size(), x);
  if (ec != std::errc() || end != token.data() + token.size() || token.empty()) return std::nullopt;
  return x;
}

std::optional<long long> parse_integer(std::string_view token) {
  token = without_plus(token);
  long long x = 0;
  auto [end, ec] = std::from_chars(token.data(), token.data() + token.size(), x);
  if (ec != std::errc() || end != token.data() + token.size() || token.empty()) return std::nullopt;
  return x;
}

}  // namespace ballast::io
