// The keys of one config table, bound to the fields of a settings struct. One schema serves every use
// of a key: reading it from a TOML table (type and range checked, file:line in every error), setting
// it by name (the calibration's free parameters), echoing every value used into summary.json, and the
// reference in docs/config.md (`ballast config-keys` prints it; a test keeps the two equal).
#pragma once
#include <functional>
#include <limits>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "ballast/sim/config/checked_table.h"

namespace ballast::sim {
struct MechanismSettings;
}

namespace ballast::sim::config {

struct Range {
  double lo = -std::numeric_limits<double>::infinity(), hi = std::numeric_limits<double>::infinity();
  bool lo_open = false, hi_open = false;
  bool admits(double v) const;
  std::string text() const;
  static Range positive() { return {0.0, std::numeric_limits<double>::infinity(), true, false}; }
  static Range non_negative() { return {0.0, std::numeric_limits<double>::infinity(), false, false}; }
  static Range fraction() { return {0.0, 1.0, false, true}; }  // [0, 1)
  static Range angle() { return {0.0, 90.0, false, true}; }    // degrees, [0, 90)
};

class Schema {
 public:
  struct KeyDoc {
    std::string key, type, default_value, unit, range, doc;
  };

  explicit Schema(std::string table) : table_(std::move(table)) {}
  const std::string& table() const { return table_; }

  Schema& number(const std::string& key, double* field, const std::string& unit, const std::string& doc, Range r = {});
  // Absent means "not set" (echoed as null); `unset_doc` says what happens then.
  Schema& optional_number(const std::string& key, std::optional<double>* field, const std::string& unit,
                          const std::string& doc, Range r = {});
  Schema& integer(const std::string& key, int* field, const std::string& doc, long lo, long hi);
  Schema& count(const std::string& key, std::int64_t* field, const std::string& doc, long long lo, long long hi);
  Schema& seed(const std::string& key, std::uint64_t* field, const std::string& doc);
  Schema& boolean(const std::string& key, bool* field, const std::string& doc);
  Schema& choice(const std::string& key, std::string* field, const std::vector<std::string>& allowed, const std::string& doc);
  Schema& numbers(const std::string& key, std::vector<double>* field, const std::string& unit, const std::string& doc,
                  Range r = {});
  Schema& vec3(const std::string& key, Vec3* field, const std::string& unit, const std::string& doc,
               double max_norm = std::numeric_limits<double>::infinity());
  // Every mechanism key (mechanisms/catalogue.h): the three choices, every mechanism's parameters, and
  // the crushing stage's keys; `crushing_key` adds the on/off switch `crushing`.
  Schema& mechanisms(MechanismSettings* m, bool crushing_key);

  // Reads every key of this schema present in `t` (the caller calls t.finish() for unknown keys).
  void read(CheckedTable& t) const;
  // A numeric key by name (number, integer, optional number, mechanism parameter); InputError for an
  // unknown key, a non-numeric one or a value out of range.
  void set(const std::string& key, double value) const;
  double get(const std::string& key) const;
  bool has(const std::string& key) const;
  bool numeric(const std::string& key) const;
  // Every key with its current value (mechanisms as the chosen ones with their parameters).
  nlohmann::json echo() const;
  std::vector<KeyDoc> docs() const;

 private:
  struct Key {
    std::string name, type, unit, doc;
    Range range;
    bool numeric = false, echoed = true;
    std::function<void(CheckedTable&, const toml::node*)> read;
    std::function<void(double)> set;
    std::function<double()> get;
    std::function<nlohmann::json()> echo;
  };
  Key& add(Key k);
  const Key* find(const std::string& key) const;
  std::string table_;
  std::vector<Key> keys_;
  std::vector<std::pair<std::string, std::function<nlohmann::json()>>> groups_;  // echoed as one block
  std::vector<std::function<void(CheckedTable&)>> checks_;  // after reading: checks across keys
};

// The reference text of several schemas (docs/config.md): one section per schema, one row per key.
std::string markdown_reference(const std::vector<const Schema*>& schemas, const std::vector<std::string>& intros);

}  // namespace ballast::sim::config
