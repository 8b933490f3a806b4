#include "ballast/sim/config/checked_table.h"

#include <cmath>
#include <filesystem>
#include <sstream>

#include "ballast/shape/io/input_file.h"
#include "ballast/shape/io/io_error.h"
#include "ballast/sim/sim_error.h"

namespace ballast::sim::config {

CheckedTable::CheckedTable(const toml::table& t, std::string file, std::string where)
    : t_(t), file_(std::move(file)), where_(std::move(where)) {}

void CheckedTable::fail(const toml::node* node, const std::string& key, const std::string& what) const {
  const auto& src = node ? node->source() : t_.source();
  std::ostringstream m;
  m << file_ << ":" << src.begin.line << ": " << (where_.empty() ? "" : where_ + ".") << key << ": " << what;
  throw InputError(m.str());
}

const toml::node* CheckedTable::node(const std::string& key) {
  seen_.insert(key);
  return t_.get(key);
}

namespace {

bool as_double(const toml::node& n, double& v) {
  if (n.is_integer()) {
    v = static_cast<double>(n.as_integer()->get());
    return true;
  }
  if (n.is_floating_point()) {
    v = n.as_floating_point()->get();
    return true;
  }
  return false;
}

std::string num(double x) {
  std::ostringstream o;
  o << x;
  return o.str();
}

}  // namespace

double CheckedTable::number(const std::string& key, double fallback, nlohmann::json& echo, const std::string& unit_note) {
  const toml::node* n = node(key);
  double v = fallback;
  if (n) {
    if (!as_double(*n, v)) fail(n, key, "expected a number" + (unit_note.empty() ? "" : " (" + unit_note + ")"));
    if (!std::isfinite(v)) fail(n, key, "expected a finite number");
  }
  echo[key] = v;
  return v;
}

double CheckedTable::positive(const std::string& key, double fallback, nlohmann::json& echo, const std::string& unit) {
  const double v = number(key, fallback, echo, unit);
  if (!(v > 0.0)) fail(node(key), key, "expected a positive value in " + unit + ", got " + std::to_string(v));
  return v;
}

std::int64_t CheckedTable::integer(const std::string& key, std::int64_t fallback, nlohmann::json& echo, std::int64_t min_value) {
  const toml::node* n = node(key);
  std::int64_t v = fallback;
  if (n) {
    if (!n->is_integer()) fail(n, key, "expected an integer");
    v = n->as_integer()->get();
    if (v < min_value) fail(n, key, "expected an integer >= " + std::to_string(min_value) + ", got " + std::to_string(v));
  }
  echo[key] = v;
  return v;
}

bool CheckedTable::boolean(const std::string& key, bool fallback, nlohmann::json& echo) {
  const toml::node* n = node(key);
  bool v = fallback;
  if (n) {
    if (!n->is_boolean()) fail(n, key, "expected true or false");
    v = n->as_boolean()->get();
  }
  echo[key] = v;
  return v;
}

std::string CheckedTable::text(const std::string& key, const std::string& fallback, nlohmann::json& echo,
                               const std::set<std::string>& allowed) {
  const toml::node* n = node(key);
  std::string v = fallback;
  if (n) {
    if (!n->is_string()) fail(n, key, "expected a string");
    v = n->as_string()->get();
  }
  if (!allowed.empty() && !allowed.count(v)) {
    std::string list;
    for (const auto& a : allowed) list += (list.empty() ? "" : " | ") + a;
    fail(n, key, "expected one of " + list + ", got '" + v + "'");
  }
  echo[key] = v;
  return v;
}

std::string CheckedTable::required_text(const std::string& key, nlohmann::json& echo) {
  if (!t_.get(key)) fail(nullptr, key, "required");
  return text(key, "", echo);
}

Vec3 CheckedTable::vec3(const std::string& key, const Vec3& fallback, nlohmann::json& echo, const std::string& unit,
                        double max_norm) {
  const toml::node* n = node(key);
  Vec3 v = fallback;
  if (n) {
    const toml::array* a = n->as_array();
    if (!a || a->size() != 3) fail(n, key, "expected three numbers [x, y, z] in " + unit);
    for (int i = 0; i < 3; ++i)
      if (!as_double(*a->get(i), v(i))) fail(n, key, "expected three numbers [x, y, z] in " + unit);
    if (!v.allFinite()) fail(n, key, "expected finite numbers");
    if (!(v.norm() <= max_norm)) fail(n, key, "expected a length of at most " + num(max_norm) + " " + unit);
  }
  echo[key] = {v.x(), v.y(), v.z()};
  return v;
}

std::vector<double> CheckedTable::numbers(const std::string& key, const std::vector<double>& fallback,
                                          nlohmann::json& echo, const std::string& unit) {
  const toml::node* n = node(key);
  std::vector<double> v = fallback;
  if (n) {
    const toml::array* a = n->as_array();
    if (!a || a->empty()) fail(n, key, "expected a list of numbers in " + unit);
    v.clear();
    for (const auto& e : *a) {
      double x;
      if (!as_double(e, x) || !std::isfinite(x)) fail(n, key, "expected a list of finite numbers in " + unit);
      v.push_back(x);
    }
  }
  echo[key] = v;
  return v;
}

void CheckedTable::finish(const std::string& docs) const {
  for (const auto& [k, v] : t_)
    if (!seen_.count(std::string(k.str()))) fail(&v, std::string(k.str()), "unknown key (see " + docs + ")");
}

toml::table parse_toml_file(const std::string& path) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const auto st = fs::status(path, ec);
  if (ec || !fs::exists(st)) throw InputError(path + ": no such file");
  if (!fs::is_regular_file(st)) throw InputError(path + ": not a regular file (expected a TOML file)");
  // Read through the library's input helper: its size limit, and a file swapped for a FIFO after the
  // check above is refused instead of blocking.
  std::string text;
  try {
    text = io::read_input_file(path);
  } catch (const io::IoError& e) {
    throw InputError(e.what());
  }
  try {
    return toml::parse(text, path);
  } catch (const toml::parse_error& e) {
    std::ostringstream m;
    m << path << ":" << e.source().begin.line << ": " << e.description();
    throw InputError(m.str());
  }
}

const toml::table& subtable(const toml::table& root, const std::string& key, const std::string& file) {
  static const toml::table empty;
  const toml::node* n = root.get(key);
  if (!n) return empty;
  if (!n->as_table()) {
    std::ostringstream m;
    m << file << ":" << n->source().begin.line << ": " << key << ": expected a table [" << key << "]";
    throw InputError(m.str());
  }
  return *n->as_table();
}

std::vector<const toml::table*> tables_of(const toml::table& root, const std::string& key, const std::string& file) {
  std::vector<const toml::table*> out;
  const toml::node* n = root.get(key);
  if (!n) return out;
  const toml::array* a = n->as_array();
  if (!a) {
    std::ostringstream m;
    m << file << ":" << n->source().begin.line << ": " << key << ": expected an array of tables [[" << key << "]]";
    throw InputError(m.str());
  }
  for (const auto& e : *a) {
    if (!e.as_table()) {
      std::ostringstream m;
      m << file << ":" << e.source().begin.line << ": " << key << ": expected a table";
      throw InputError(m.str());
    }
    out.push_back(e.as_table());
  }
  return out;
}

void only_sections(const toml::table& root, const std::set<std::string>& known, const std::string& file,
                   const std::string& docs) {
  for (const auto& [k, v] : root)
    if (!known.count(std::string(k.str()))) {
      std::string list;
      for (const auto& s : known) list += (list.empty() ? "" : ", ") + s;
      std::ostringstream m;
      m << file << ":" << v.source().begin.line << ": " << k.str() << ": unknown section (expected " << list
        << "; see " << docs << ")";
      throw InputError(m.str());
    }
}

}  // namespace ballast::sim::config
