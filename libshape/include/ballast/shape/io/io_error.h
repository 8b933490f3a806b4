// The one exception of the format readers and writers: a file that cannot be opened, read, parsed or
// written. The message names the file (and the line, where there is one) and what was expected.
#pragma once
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>

#include "ballast/shape/types.h"

namespace ballast::io {

class IoError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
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
