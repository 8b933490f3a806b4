// Decimal text for doubles that survives a round trip bit for bit, and strict parsing of numbers.
//
// Writing uses the shortest decimal that reads back to the same double (std::to_chars), which is
// never longer than %.17g and is exact in both directions with any correctly rounding reader
// (std::from_chars, glibc strtod, Python float). Parsing is locale-independent.
#pragma once
#include <optional>
#include <ostream>
#include <string>
#include <string_view>

#include "ballast/shape/types.h"

namespace ballast::io {

std::string exact_decimal(double x);
void write_exact(std::ostream& out, double x);
// "x y z" (separator between components configurable, e.g. ',' for JSON-like layouts).
void write_exact(std::ostream& out, const Vec3& v, char separator = ' ');

// The whole token as a number; nullopt if it is not one (trailing characters, empty, out of range).
// A leading '+' is accepted. NaN and infinities are parsed (so the caller can say so precisely).
std::optional<double> parse_double(std::string_view token);
std::optional<long long> parse_integer(std::string_view token);

}  // namespace ballast::io
