#include "ballast/shape/io/output_set.h"

#include <fcntl.h>
#include <stdio.h>  // renameat2, RENAME_EXCHANGE (glibc >= 2.28)
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <filesystem>

namespace ballast::io {

namespace fs = std::filesystem;

namespace {

// Absolute, normalised, without a trailing separator; a symbolic link to a folder is resolved, so the
// commit replaces the folder it points to and not the link.
fs::path final_path(const std::string& dir) {
  fs::path p = fs::absolute(fs::path(dir)).lexically_normal();
  if (!p.has_filename() && p.has_parent_path() && p != p.root_path()) p = p.parent_path();
  std::error_code ec;
  if (fs::is_symlink(fs::symlink_status(p, ec))) {
    const fs::path target = fs::canonical(p, ec);
    if (!ec) p = target;
  }
  return p;
}

// The nearest ancestor of `p` (or p itself) that exists.
fs::path existing_ancestor(fs::path p) {
  std::error_code ec;
  while (!fs::exists(fs::symlink_status(p, ec)) && p.has_parent_path() && p != p.parent_path()) p = p.parent_path();
  return p;
}

bool inside(const fs::path& p, const fs::path& folder) {
  auto [a, b] = std::mismatch(folder.begin(), folder.end(), p.begin(), p.end());
  return a == folder.end();
}

// Canonical where possible (the file exists), else absolute and normalised.
fs::path resolved(const std::string& path) {
  std::error_code ec;
  fs::path p = fs::canonical(path, ec);
  return ec ? fs::absolute(path).lexically_normal() : p;
}

// Every non-folder below `root`, relative to it, folders first in each level (sorted, so the commit order
// is reproducible).
void list_files(const fs::path& root, const fs::path& rel, std::vector<fs::path>& files, std::vector<fs::path>& dirs) {
  std::vector<fs::directory_entry> entries;
  for (const auto& e : fs::directory_iterator(root / rel)) entries.push_back(e);
  std::sort(entries.begin(), entries.end());
  for (const auto& e : entries) {
    const fs::path r = rel / e.path().filename();
    if (e.is_directory() && !e.is_symlink()) {
      dirs.push_back(r);
      list_files(root, r, files, dirs);
    } else {
      files.push_back(r);
    }
  }
}

bool is_dir_no_follow(const fs::path& p) {
  std::error_code ec;
  return fs::is_directory(fs::symlink_status(p, ec));
}

bool exists_no_follow(const fs::path& p) {
  std::error_code ec;
  return fs::exists(fs::symlink_status(p, ec));
}

// Hard-links into `stage` every entry of `final` that the stage does not have, recursively; false if
// the file system refuses (no hard links, a mount point inside), so the caller falls back.
bool link_missing(const fs::path& final, const fs::path& stage, const fs::path& rel) {
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(final / rel, ec)) {
    const fs::path r = rel / e.path().filename();
    const bool is_dir = is_dir_no_follow(e.path());
    if (exists_no_follow(stage / r)) {
      if (is_dir && is_dir_no_follow(stage / r) && !link_missing(final, stage, r)) return false;
      continue;  // replaced by this run's file (or a conflict, refused before)
    }
    if (is_dir) {
      struct stat st {};
      if (::lstat(e.path().c_str(), &st) != 0 || ::mkdir((stage / r).c_str(), st.st_mode & 07777) != 0) return false;
      if (!link_missing(final, stage, r)) return false;
    } else if (::linkat(AT_FDCWD, e.path().c_str(), AT_FDCWD, (stage / r).c_str(), 0) != 0) {
      return false;
    }
  }
  return !ec;
}

// After the exchange, `old` holds the previous folder. Its entries are either in `now` too (the same
// file through a hard link, or replaced by this run), and are unlinked, or appeared after the linking
// (another process), and are moved over. Then the empty folders go.
void tidy_old(const fs::path& old, const fs::path& now) {
  std::vector<fs::path> files, dirs;
  list_files(old, {}, files, dirs);
  for (const fs::path& r : files) {
    if (exists_no_follow(now / r)) {
      fs::remove(old / r);
    } else {
      fs::create_directories((now / r).parent_path());
      fs::rename(old / r, now / r);
    }
  }
  std::reverse(dirs.begin(), dirs.end());
  for (const fs::path& r : dirs) fs::remove(old / r);
  fs::remove(old);
}

}  // namespace

void check_output_dir(const std::string& dir, const std::string& option) {
  const std::string what = option + " " + dir;
  if (dir.empty()) throw IoError(option + ": expected a folder name, got ''");
  const fs::path p = final_path(dir);
  std::error_code ec;
  const fs::file_status st = fs::status(p, ec);
  if (fs::exists(st)) {
    if (!fs::is_directory(st)) throw IoError(what + ": exists and is not a folder (expected a folder for the outputs)");
    if (::access(p.c_str(), W_OK | X_OK) != 0)
      throw IoError(what + ": the folder is not writable: " + std::strerror(errno));
    return;
  }
  if (fs::is_symlink(fs::symlink_status(p, ec)))
    throw IoError(what + ": a symbolic link to nothing, expected a folder or a new name");
  const fs::path ancestor = existing_ancestor(p);
  if (!fs::is_directory(fs::status(ancestor, ec)))
    throw IoError(what + ": lies inside " + ancestor.string() + ", which is not a folder");
  if (::access(ancestor.c_str(), W_OK | X_OK) != 0)
    throw IoError(what + ": cannot create it in " + ancestor.string() + ": " + std::strerror(errno));
}

void check_output_file(const std::string& path, const std::string& what) {
  const std::string name = what + " " + path;
  if (path.empty()) throw IoError(what + ": expected a file name, got ''");
  std::error_code ec;
  const fs::file_status st = fs::status(path, ec);
  if (fs::is_directory(st)) throw IoError(name + ": is a folder, expected a file name");
  if (fs::exists(st) && !fs::is_regular_file(st))
    throw IoError(name + ": exists and is not a regular file (a FIFO or a device?)");
  fs::path folder = fs::absolute(path).lexically_normal().parent_path();
  if (!fs::exists(folder, ec)) throw IoError(name + ": the folder " + folder.string() + " does not exist");
  if (!fs::is_directory(folder, ec)) throw IoError(name + ": " + folder.string() + " is not a folder");
  if (::access(folder.c_str(), W_OK | X_OK) != 0)
    throw IoError(name + ": cannot write in " + folder.string() + ": " + std::strerror(errno));
}

void check_output_apart(const std::string& dir, const std::vector<std::string>& inputs, const std::string& option) {
  std::error_code ec;
  fs::path out = fs::weakly_canonical(final_path(dir), ec);
  if (ec) out = final_path(dir);
  for (const std::string& input : inputs) {
    const fs::path in = resolved(input);
    if (in == out) throw IoError(option + " " + dir + ": is the input " + input + " itself (choose another folder)");
    if (inside(in, out))
      throw IoError(option + " " + dir + ": the folder holds the input " + input +
                    "; the outputs would replace or be mixed with the inputs (choose another folder)");
    if (fs::is_directory(in, ec) && inside(out, in))
      throw IoError(option + " " + dir + ": lies inside the input folder " + input +
                    "; the next run would read the outputs as inputs (choose a folder outside it)");
  }
}

OutputSet::OutputSet(const std::string& dir, const std::string& option) : dir_(dir), option_(option) {
  check_output_dir(dir, option);
  const fs::path final = final_path(dir);
  final_ = final.string();
  // Beside the output folder, or beside its first missing ancestor, so that the commit is a rename
  // within one file system. The root folder has no sibling: stage inside it.
  fs::path anchor = final;
  while (!exists_no_follow(anchor.parent_path()) && anchor.parent_path() != anchor) anchor = anchor.parent_path();
  const std::string name = "." + (anchor.has_filename() ? anchor.filename().string() : std::string("out")) +
                           ".ballast-stage-" + std::to_string(::getpid());
  const fs::path stage = anchor == anchor.root_path() ? anchor / name : anchor.parent_path() / name;
  std::error_code ec;
  fs::remove_all(stage, ec);  // a leftover of this pid's predecessor
  if (::mkdir(stage.c_str(), 0777) != 0)
    throw IoError(option + " " + dir + ": cannot create the staging folder " + stage.string() + ": " +
                  std::strerror(errno));
  stage_ = stage.string();
}

OutputSet::~OutputSet() {
  if (committed_ || stage_.empty()) return;
  std::error_code ignored;
  fs::remove_all(stage_, ignored);
}

std::string OutputSet::path(const std::string& relative) const {
  const fs::path p = fs::path(stage_) / relative;
  std::error_code ec;
  fs::create_directories(p.parent_path(), ec);
  if (ec) throw IoError("cannot create " + p.parent_path().string() + ": " + ec.message());
  return p.string();
}

void OutputSet::protect(const std::vector<std::string>& inputs) {
  for (const std::string& in : inputs) protected_.push_back(in);
}

void OutputSet::commit() {
  if (committed_) return;
  const fs::path final(final_), stage(stage_);
  auto fail = [&](const std::string& what) { throw IoError("cannot write the outputs to " + dir_ + ": " + what); };
  std::vector<fs::path> files, dirs;
  try {
    list_files(stage, {}, files, dirs);
  } catch (const fs::filesystem_error& e) {
    fail(e.what());
  }
  // Refusals first, so that a refused commit changes nothing.
  std::error_code ec;
  for (const fs::path& r : files) {
    const fs::path target = final / r;
    if (is_dir_no_follow(target)) fail("a folder " + target.string() + " is in the way of the file " + r.string());
    for (const std::string& in : protected_)
      if (exists_no_follow(target) && fs::equivalent(target, in, ec))
        fail("the output " + r.string() + " would replace the input " + in + " (choose another " + option_ + ")");
  }
  for (const fs::path& r : dirs)
    if (exists_no_follow(final / r) && !is_dir_no_follow(final / r))
      fail("the file " + (final / r).string() + " is in the way of the folder " + r.string());

  if (!exists_no_follow(final)) {
    fs::create_directories(final.parent_path(), ec);
    if (!ec && ::rename(stage.c_str(), final.c_str()) == 0) {
      committed_ = true;
      return;
    }
    if (!exists_no_follow(final)) fail(ec ? ec.message() : std::strerror(errno));
    // Created meanwhile by someone else: merge into it as below.
  }

  // Exchange, unless the working directory is in the output folder (its holder would be left in the
  // removed old folder).
  const fs::path cwd = fs::current_path(ec);
  const bool cwd_inside = !ec && inside(cwd, final);
  if (!cwd_inside && link_missing(final, stage, {})) {
    struct stat st {};
    if (::stat(final.c_str(), &st) == 0) ::chmod(stage.c_str(), st.st_mode & 07777);
    if (::renameat2(AT_FDCWD, stage.c_str(), AT_FDCWD, final.c_str(), RENAME_EXCHANGE) == 0) {
      committed_ = true;
      try {
        tidy_old(stage, final);
      } catch (const fs::filesystem_error& e) {
        throw IoError("wrote the outputs to " + dir_ + ", but could not remove its previous version, left in " +
                      stage_ + ": " + e.what());
      }
      return;
    }
  }
  // File by file: our files only (the stage may also hold links made above, which stay and go with it).
  try {
    for (const fs::path& r : dirs) fs::create_directories(final / r);
    for (const fs::path& r : files) fs::rename(stage / r, final / r);
  } catch (const fs::filesystem_error& e) {
    fail(std::string(e.what()) + " (some outputs may have been moved in already)");
  }
  committed_ = true;
  fs::remove_all(stage, ec);
}

}  // namespace ballast::io
