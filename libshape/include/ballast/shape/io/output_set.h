// Output folders that appear complete or not at all. A command that writes several files (convert,
// stats, compare, generate, make-scans; the DEM commands) writes them all into a staging folder beside
// its output folder and commits at the end; a failure before the commit (a full disk, a bad input
// found halfway, an exception, a kill) leaves the output folder exactly as it was.
//
// The commit (docs/robustness.md has the reasoning):
//  - output folder absent: the staging folder is renamed to it, one atomic rename;
//  - output folder present: files in it that this run does not write (the user's, or an earlier
//    run's) are hard-linked into the staging folder, which is then swapped with the output folder in
//    one atomic rename (renameat2 RENAME_EXCHANGE), and the old folder is removed; nothing that was
//    there is lost except the files of the same name that this run replaces;
//  - where that cannot work (the output folder is the working directory or holds it, a file system
//    without hard links or without RENAME_EXCHANGE, a mount point inside), the files are renamed into
//    the output folder one by one, after all of them are complete.
// A process killed before its commit leaves a hidden staging folder ".<name>.ballast-stage-<pid>"
// beside the output folder; it holds nothing the user needs and can be deleted.
#pragma once
#include <string>
#include <vector>

#include "ballast/shape/io/io_error.h"

namespace ballast::io {

// Checks, before any work, that `dir` can be an output folder: an existing, writable folder, or
// absent with a writable folder as its nearest existing ancestor. IoError "<option> <dir>: exists and
// is not a folder" (an existing file, a FIFO...), "... inside <file>, which is not a folder", "... is
// not writable". `option` names the command-line option in the message.
void check_output_dir(const std::string& dir, const std::string& option = "--out");

// Checks, before any work, that `path` can be written as one output file (write_file_atomically puts a
// temporary beside it): not an existing folder or special file, in an existing, writable folder.
// IoError "<what> <path>: is a folder, expected a file name", "...: the folder <f> does not exist".
void check_output_file(const std::string& path, const std::string& what = "OUT");

// Refuses an output folder that holds one of the inputs (at any depth) or lies inside an input folder,
// where the outputs would replace inputs or be read as inputs by the next run. IoError naming both.
void check_output_apart(const std::string& dir, const std::vector<std::string>& inputs,
                        const std::string& option = "--out");

class OutputSet {
 public:
  // check_output_dir, then creates the staging folder. IoError if either fails.
  explicit OutputSet(const std::string& dir, const std::string& option = "--out");
  // Removes the staging folder unless committed.
  ~OutputSet();
  OutputSet(const OutputSet&) = delete;
  OutputSet& operator=(const OutputSet&) = delete;

  // The output folder as given, for messages.
  const std::string& dir() const { return dir_; }
  // The staging folder: every output goes in here (subfolders allowed).
  const std::string& stage() const { return stage_; }
  // stage()/relative, with its parent folders created.
  std::string path(const std::string& relative) const;
  // Files the commit must never replace (the command's inputs): if one of the staged files would land
  // on one of them, the commit throws an IoError and changes nothing.
  void protect(const std::vector<std::string>& inputs);
  // Moves the staged outputs into the output folder as described above. IoError if that fails; the
  // output folder is then as it was, except in the file-by-file fallback (the message says so).
  void commit();

 private:
  std::string dir_, option_, final_, stage_;
  std::vector<std::string> protected_;
  bool committed_ = false;
};

}  // namespace ballast::io
