// The one exception of the format readers and writers: a file that cannot be opened, read, parsed or
// written. The message names the file (and the line, where there is one) and what was expected.
#pragma once
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>

#include "ballast/shape/types.h"

namespace ballast::io {

// Messages quote what a file holds ("got 'x1'"), and a binary or corrupt file holds anything: the
// message is made one printable line of valid UTF-8 (control characters and invalid bytes become
// \xNN), so that it can be printed and stored in a JSON report as it is; a text longer than 900
// bytes keeps its first 600 and last 200 and says how many are left out between them.
std::string printable(std::string_view text);

class IoError : public std::runtime_error {
 public:
  explicit IoError(const std::string& message) : std::runtime_error(printable(message)) {}
  explicit IoError(const char* message) : IoError(std::string(message)) {}
};

// Runs `build` (typically a ConvexPolyhedron constructor) and turns a GeometryError into an IoError
// prefixed with `where` ("rock.off", "set.shapes.json: shape 3 ('a')"), so that a caller that reads a
// file has one exception to catch and always learns which file, and which part of it, was bad.
template <class Build>
auto with_file_context(std::string_view where, Build&& build) -> decltype(build()) {
  try {
    return std::forward<Build>(build)();
  } catch (const GeometryError& e) {
    throw IoError(std::string(where) + ": " + e.what());
  }
}

}  // namespace ballast::io
