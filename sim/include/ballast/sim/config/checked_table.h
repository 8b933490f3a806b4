// One table of a TOML file whose keys are checked off as they are read: a value of the wrong type or
// out of range, a missing required key and, at finish(), any key nobody read are InputErrors naming
// "<file>:<line>: <table>.<key>: <what was expected>". Every config of the simulator (scene files,
// `hummel --config`, `crush-test --config`, calibration configs) reads its tables through this.
#pragma once
#include <limits>
#include <nlohmann/json.hpp>
#include <set>
#include <string>
#include <toml++/toml.h>
#include <vector>

#include "ballast/shape/types.h"

namespace ballast::sim::config {

class CheckedTable {
 public:
  CheckedTable(const toml::table& t, std::string file, std::string where);

  [[noreturn]] void fail(const toml::node* node, const std::string& key, const std::string& what) const;
  // The node of `key` (or null), marking the key as read.
  const toml::node* node(const std::string& key);
  bool has(const std::string& key) const { return t_.get(key) != nullptr; }

  // Each reader returns `fallback` when the key is absent and records the value used in `echo[key]`.
  double number(const std::string& key, double fallback, nlohmann::json& echo, const std::string& unit_note = "");
  double positive(const std::string& key, double fallback, nlohmann::json& echo, const std::string& unit);
  std::int64_t integer(const std::string& key, std::int64_t fallback, nlohmann::json& echo, std::int64_t min_value);
  bool boolean(const std::string& key, bool fallback, nlohmann::json& echo);
  std::string text(const std::string& key, const std::string& fallback, nlohmann::json& echo,
                   const std::set<std::string>& allowed = {});
  std::string required_text(const std::string& key, nlohmann::json& echo);
  // `max_norm`: the largest length the vector may have (a cap on speeds and positions: a value beyond it
  // is a typo or a hostile file, and would overflow the energy ledger).
  Vec3 vec3(const std::string& key, const Vec3& fallback, nlohmann::json& echo, const std::string& unit,
            double max_norm = std::numeric_limits<double>::infinity());
  std::vector<double> numbers(const std::string& key, const std::vector<double>& fallback, nlohmann::json& echo,
                              const std::string& unit);
  // Every key of the table was read; otherwise "unknown key (see <docs>)".
  void finish(const std::string& docs = "docs/config.md") const;
  const toml::table& raw() const { return t_; }
  const std::string& file() const { return file_; }
  const std::string& where() const { return where_; }

 private:
  const toml::table& t_;
  std::string file_, where_;
  std::set<std::string> seen_;
};

// Parses a TOML file; a syntax error is an InputError "<file>:<line>: <what>". Refuses a path that is
// not a regular file (a directory, a FIFO) before reading it.
toml::table parse_toml_file(const std::string& path);
// The [key] sub-table of `root` (an empty table when absent); a non-table is an InputError.
const toml::table& subtable(const toml::table& root, const std::string& key, const std::string& file);
// The [[key]] tables of `root`; a non-array or a non-table element is an InputError.
std::vector<const toml::table*> tables_of(const toml::table& root, const std::string& key, const std::string& file);
// Every top-level key of `root` is one of `known`; otherwise "<file>:<line>: <key>: unknown section".
void only_sections(const toml::table& root, const std::set<std::string>& known, const std::string& file,
                   const std::string& docs);

}  // namespace ballast::sim::config
