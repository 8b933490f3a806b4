// Reading a JSON file for the project's readers (shape sets; the stages' JSON outputs; configs): the
// bytes through read_input_file, and every parse problem as one IoError naming the file, the line and
// column, and the member being read: "set.shapes.json:12:18: the number 1e400 at shapes[0].vertices[3][1]
// is out of range of a double, expected a finite number", "set.shapes.json: not valid JSON: parse error
// at line 3, column 7: ... (at shapes[2].name)".
#pragma once
#include <nlohmann/json.hpp>
#include <string>

#include "ballast/shape/io/io_error.h"

namespace ballast::io {

nlohmann::json read_json_file(const std::string& path);
// The same for text already read; `path` only names it in messages.
nlohmann::json parse_json_text(const std::string& path, const std::string& text);

}  // namespace ballast::io
