// Line-by-line tokenizer shared by the text formats (OFF, OBJ, ascii STL, Yade text): skips blank lines
// and comments, splits on whitespace, converts tokens strictly, and words every error as
// "path:line: what was wrong, what was expected".
#pragma once
#include <string>
#include <string_view>
#include <vector>

#include "ballast/shape/io/io_error.h"
#include "ballast/shape/types.h"

namespace ballast::io {

// "path:line: what" (just "path: what" for line 0, i.e. before the first line).
IoError error_at(std::string_view path, int line, std::string_view what);

class TextReader {
 public:
  // `comment` starts a comment that runs to the end of the line; '\0' for formats without comments.
  TextReader(std::string path, std::string text, char comment = '#');
  // Tokens are views into the owned text: moving or copying would leave them dangling.
  TextReader(const TextReader&) = delete;
  TextReader& operator=(const TextReader&) = delete;

  // Advances to the next line with at least one token. False at the end of the text.
  bool next();
  // Like next(), but running out of lines is an error: "unexpected end of file, expected <what>".
  void expect_line(std::string_view what);

  size_t size() const { return tokens_.size(); }
  std::string_view operator[](size_t i) const { return tokens_[i]; }
  const std::string& path() const { return path_; }
  int line_number() const { return line_; }
  bool at_end() const { return pos_ >= text_.size(); }
  // Bytes after the current line: what a count on this line must fit in.
  size_t remaining() const { return pos_ >= text_.size() ? 0 : text_.size() - pos_; }

  [[noreturn]] void fail(std::string_view what) const;
  // Exactly n tokens from `first` on, else "expected 3 coordinates, got 2".
  void expect_count(size_t first, size_t n, std::string_view what) const;
  // Token i as a finite double / an integer; `what` names it in the error ("x coordinate").
  double number(size_t i, std::string_view what) const;
  long long integer(size_t i, std::string_view what) const;
  // Tokens first, first+1, first+2 as a point: finite (unless allow_non_finite) and within
  // +-kMaxCoordinate (input_file.h). `context` prefixes the error ("triangle 12: ").
  Vec3 point(size_t first, std::string_view context = {}, bool allow_non_finite = false) const;

 private:
  std::string path_;
  std::string text_;
  char comment_;
  size_t pos_ = 0;
  int line_ = 0;
  std::vector<std::string_view> tokens_;
};

}  // namespace ballast::io
