// Whole-file reads, and writes that are all or nothing: every writer of the library goes through
// write_file_atomically, so a crash, a full disk or an exception never leaves a truncated file behind
// and never destroys the previous version of the target.
#pragma once
#include <functional>
#include <ostream>
#include <string>

#include "ballast/shape/io/io_error.h"

namespace ballast::io {

// Writes through `writer` into "<path>.tmp-<pid>" beside the target, checks the stream, then renames
// it over `path` (atomic on POSIX). On any failure — the writer throws, the stream fails, the rename
// fails — the temporary is removed, the target is untouched, and an IoError naming `path` is thrown
// (an IoError from the writer itself is passed on unchanged).
void write_file_atomically(const std::string& path, const std::function<void(std::ostream&)>& writer);

// The file's bytes: read_input_file (input_file.h), so regular files only, within the size limit.
// IoError "cannot open <path>: <strerror>", "cannot read <path>: <strerror>", or what the check refused.
std::string read_file(const std::string& path);

}  // namespace ballast::io
