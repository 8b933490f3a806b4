#include "ballast/shape/io/text_reader.h"

#include <cmath>

#include "ballast/shape/io/input_file.h"
#include "ballast/shape/io/number_text.h"

namespace ballast::io {

IoError error_at(std::string_view path, int line, std::string_view what) {
  std::string message(path);
  if (line > 0) message += ":" + std::to_string(line);
  message += ": ";
  message += what;
  return IoError(message);
}

TextReader::TextReader(std::string path, std::string text, char comment)
    : path_(std::move(path)), text_(std::move(text)), comment_(comment) {}

bool TextReader::next() {
  tokens_.clear();
  while (tokens_.empty() && pos_ < text_.size()) {
    size_t end = text_.find('\n', pos_);
    if (end == std::string::npos) end = text_.size();
    std::string_view line(text_.data() + pos_, end - pos_);
    pos_ = end + 1;
    ++line_;
    if (comment_ != '\0') line = line.substr(0, line.find(comment_));
    // '\r' counts as whitespace so that files written on Windows read the same.
    constexpr std::string_view kSpace = " \t\r\f\v";
    for (size_t i = line.find_first_not_of(kSpace); i != std::string_view::npos;
         i = line.find_first_not_of(kSpace, i)) {
      size_t j = line.find_first_of(kSpace, i);
      if (j == std::string_view::npos) j = line.size();
      tokens_.push_back(line.substr(i, j - i));
      i = j;
    }
  }
  return !tokens_.empty();
}

void TextReader::expect_line(std::string_view what) {
  if (!next()) fail("unexpected end of file, expected " + std::string(what));
}

void TextReader::fail(std::string_view what) const { throw error_at(path_, line_, what); }

void TextReader::expect_count(size_t first, size_t n, std::string_view what) const {
  size_t got = tokens_.size() > first ? tokens_.size() - first : 0;
  if (got != n) fail("expected " + std::to_string(n) + " " + std::string(what) + ", got " + std::to_string(got));
}

double TextReader::number(size_t i, std::string_view what) const {
  std::string_view token = tokens_.at(i);
  auto x = parse_double(token);
  if (!x) fail("expected a number for the " + std::string(what) + ", got '" + std::string(token) + "'");
  if (!std::isfinite(*x)) fail("the " + std::string(what) + " is '" + std::string(token) + "', expected a finite number");
  return *x;
}

long long TextReader::integer(size_t i, std::string_view what) const {
  std::string_view token = tokens_.at(i);
  auto x = parse_integer(token);
  if (!x) fail("expected an integer for the " + std::string(what) + ", got '" + std::string(token) + "'");
  return *x;
}

Vec3 TextReader::point(size_t first, std::string_view context, bool allow_non_finite) const {
  Vec3 p;
  for (int k = 0; k < 3; ++k) {
    const std::string_view token = tokens_.at(first + k);
    const auto x = parse_double(token);
    if (!x)
      fail(std::string(context) + "expected a number for the " + "xyz"[k] + " coordinate, got '" + std::string(token) +
           "'");
    p[k] = *x;
  }
  if (allow_non_finite && !p.allFinite()) return p;
  if (const std::string problem = coordinate_problem(p.x(), p.y(), p.z()); !problem.empty())
    fail(std::string(context) + problem);
  return p;
}

}  // namespace ballast::io
