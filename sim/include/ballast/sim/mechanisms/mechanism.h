// What every mechanism of the simulator declares about itself: its name, one line of description, and
// its parameters (key, unit, default, allowed range, meaning). The configuration layer reads the keys
// from any config, checks them against the range, echoes them into summary.json and lists them in
// docs/config.md; the mechanism's factory receives the values. See docs/mechanisms.md for how to add one.
#pragma once
#include <functional>
#include <limits>
#include <map>
#include <memory>
#include <string>
#include <vector>

namespace ballast::sim {

struct ParamSpec {
  std::string key;  // e.g. "unloading_stiffness_ratio"; the same key in two mechanisms is one shared parameter
  double default_value = 0.0;
  std::string unit;  // "N/m^3", "Pa m", "1" for a ratio
  std::string doc;   // what it means, one line
  double min = -std::numeric_limits<double>::infinity();
  double max = std::numeric_limits<double>::infinity();
  bool min_open = false, max_open = false;  // (min, ...) instead of [min, ...
  std::string range_text() const;
  bool admits(double v) const;
};

// The parameter values a mechanism is built with: every key of its ParamSpecs.
using ParamValues = std::map<std::string, double>;

template <class Law>
struct MechanismEntry {
  std::string name;  // what a config's choice key names it by
  std::string doc;
  std::vector<ParamSpec> params;
  std::function<std::shared_ptr<const Law>(const ParamValues&)> make;
};

}  // namespace ballast::sim
