// Output sets: complete or not at all, never touching unrelated files, refusing impossible targets early.
#include <sys/stat.h>
#include <unistd.h>

#include <catch2/catch.hpp>
#include <filesystem>
#include <fstream>

#include "ballast/shape/io/atomic_file.h"
#include "ballast/shape/io/output_set.h"
#include "test_io_support.h"

using namespace ballast;
using namespace ballast::test;
using Catch::Matchers::Contains;
namespace fs = std::filesystem;

namespace {

void put(const std::string& path, const std::string& text) {
  io::write_file_atomically(path, [&](std::ostream& out) { out << text; });
}

std::vector<std::string> tree(const std::string& root) {
  std::vector<std::string> names;
  for (const auto& e : fs::recursive_directory_iterator(root))
    names.push_back(fs::relative(e.path(), root).string() + (e.is_directory() ? "/" : ""));
  std::sort(names.begin(), names.end());
  return names;
}

// Runs `body` in `dir` as the working directory.
template <class Body>
void in_directory(const std::string& dir, Body&& body) {
  const fs::path old = fs::current_path();
  fs::current_path(dir);
  try {
    body();
  } catch (...) {
    fs::current_path(old);
    throw;
  }
  fs::current_path(old);
}

}  // namespace

TEST_CASE("io: an output set appears only at its commit, in a new folder and its missing parents", "[io]") {
  TempDir dir;
  const std::string out = dir.file("a/b/out");
  {
    io::OutputSet set(out);
    put(set.path("one.csv"), "1\n");
    put(set.path("sub/two.json"), "{}\n");
    CHECK_FALSE(fs::exists(dir.file("a")));  // staged beside the first missing ancestor
    set.commit();
  }
  CHECK(tree(out) == std::vector<std::string>{"one.csv", "sub/", "sub/two.json"});
  CHECK(dir.listing() == std::vector<std::string>{"a"});  // no staging folder left
}

TEST_CASE("io: an output set that is not committed leaves no trace and the old outputs intact", "[io]") {
  TempDir dir;
  const std::string out = dir.file("out");
  fs::create_directory(out);
  put(out + "/shapes.csv", "old rows\n");
  put(out + "/summary.json", "old summary\n");
  try {
    io::OutputSet set(out);
    put(set.path("shapes.csv"), "new rows\n");
    throw std::runtime_error("disk full while writing summary.json");
  } catch (const std::runtime_error&) {
  }
  CHECK(slurp(out + "/shapes.csv") == "old rows\n");
  CHECK(slurp(out + "/summary.json") == "old summary\n");
  CHECK(dir.listing() == std::vector<std::string>{"out"});
}

TEST_CASE("io: committing into an existing folder replaces same-named files and keeps every other file", "[io]") {
  TempDir dir;
  const std::string out = dir.file("out");
  fs::create_directories(out + "/notes/deep");
  put(out + "/summary.json", "old summary\n");
  put(out + "/mine.txt", "the user's file\n");
  put(out + "/notes/deep/keep.md", "kept\n");
  fs::create_symlink("mine.txt", out + "/link_to_mine");
  ::chmod(out.c_str(), 0750);
  struct stat before {};
  REQUIRE(::stat((out + "/mine.txt").c_str(), &before) == 0);
  {
    io::OutputSet set(out);
    put(set.path("summary.json"), "new summary\n");
    put(set.path("notes/new.csv"), "new\n");
    set.commit();
  }
  CHECK(slurp(out + "/summary.json") == "new summary\n");
  CHECK(slurp(out + "/mine.txt") == "the user's file\n");
  CHECK(slurp(out + "/notes/deep/keep.md") == "kept\n");
  CHECK(slurp(out + "/notes/new.csv") == "new\n");
  CHECK(fs::read_symlink(out + "/link_to_mine") == "mine.txt");
  struct stat st {};
  ::stat((out + "/mine.txt").c_str(), &st);
  CHECK(st.st_ino == before.st_ino);  // the same file, not a copy
  CHECK(st.st_nlink == 1);            // the staging link is gone with the old folder
  ::stat(out.c_str(), &st);
  CHECK((st.st_mode & 0777) == 0750);
  CHECK(dir.listing() == std::vector<std::string>{"out"});
}

TEST_CASE("io: an output set into the working directory commits file by file", "[io]") {
  TempDir dir;
  const std::string out = dir.file("here");
  fs::create_directory(out);
  put(out + "/mine.txt", "the user's file\n");
  in_directory(out, [&] {
    io::OutputSet set(".");
    put(set.path("compare.json"), "{}\n");
    set.commit();
    CHECK(fs::exists("compare.json"));  // the working directory is still the output folder
  });
  CHECK(tree(out) == std::vector<std::string>{"compare.json", "mine.txt"});
  CHECK(dir.listing() == std::vector<std::string>{"here"});
}

TEST_CASE("io: an existing file as output folder is refused before any work, in one line", "[io]") {
  TempDir dir;
  const std::string file = dir.write("afile", "data");
  CHECK(io_error_of([&] { io::check_output_dir(file); }) ==
        "--out " + file + ": exists and is not a folder (expected a folder for the outputs)");
  CHECK_THAT(io_error_of([&] { io::OutputSet set(file + "/sub"); }),
             Contains("--out " + file + "/sub") && Contains("inside") && Contains("not a folder"));
  CHECK_THAT(io_error_of([&] { io::OutputSet set(""); }), Contains("--out"));
  const std::string fifo = dir.file("fifo");
  REQUIRE(::mkfifo(fifo.c_str(), 0600) == 0);
  CHECK_THAT(io_error_of([&] { io::check_output_dir(fifo, "--out-dir"); }),
             Contains("--out-dir") && Contains("not a folder"));
  CHECK(slurp(file) == "data");
  CHECK(dir.listing() == std::vector<std::string>{"afile", "fifo"});
  if (::geteuid() != 0) {  // root writes anywhere
    fs::create_directory(dir.file("locked"));
    ::chmod(dir.file("locked").c_str(), 0500);
    CHECK_THAT(io_error_of([&] { io::check_output_dir(dir.file("locked/out")); }), Contains("cannot create"));
  }
}

TEST_CASE("io: an output folder that holds an input, or lies inside an input folder, is refused", "[io]") {
  TempDir dir;
  fs::create_directory(dir.file("scans"));
  const std::string scan = dir.write("scans/rock.off", "OFF\n");
  CHECK_THAT(io_error_of([&] { io::check_output_apart(dir.file("scans"), {scan}); }),
             Contains("holds the input") && Contains("rock.off"));
  CHECK_THAT(io_error_of([&] { io::check_output_apart(dir.file("scans"), {dir.file("scans")}); }),
             Contains("is the input"));
  CHECK_THAT(io_error_of([&] { io::check_output_apart(dir.file("scans/out"), {dir.file("scans")}); }),
             Contains("inside the input folder"));
  CHECK_THAT(io_error_of([&] { io::check_output_apart(dir.file("."), {scan}); }), Contains("holds the input"));
  CHECK_NOTHROW(io::check_output_apart(dir.file("out"), {scan, dir.file("scans")}));
  CHECK_NOTHROW(io::check_output_apart(dir.file("scans_out"), {dir.file("scans")}));  // a prefix, not a parent
}

TEST_CASE("io: a commit that would replace a protected input changes nothing", "[io]") {
  TempDir dir;
  const std::string out = dir.file("out");
  fs::create_directory(out);
  const std::string input = dir.write("out/rocks.shapes.json", "the input set\n");
  io::OutputSet set(out);
  set.protect({input});
  put(set.path("rocks.shapes.json"), "generated\n");
  CHECK_THAT(io_error_of([&] { set.commit(); }), Contains("would replace the input") && Contains("rocks.shapes.json"));
  CHECK(slurp(input) == "the input set\n");
}

TEST_CASE("io: a folder in the way of an output file is refused before anything moves", "[io]") {
  TempDir dir;
  const std::string out = dir.file("out");
  fs::create_directories(out + "/summary.json");
  put(out + "/a.csv", "old\n");
  io::OutputSet set(out);
  put(set.path("a.csv"), "new\n");
  put(set.path("summary.json"), "{}\n");
  CHECK_THAT(io_error_of([&] { set.commit(); }), Contains("in the way"));
  CHECK(slurp(out + "/a.csv") == "old\n");
}
