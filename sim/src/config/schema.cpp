#include "ballast/sim/config/schema.h"

#include <cmath>
#include <sstream>

#include "ballast/sim/mechanisms/catalogue.h"
#include "ballast/sim/sim_error.h"

namespace ballast::sim::config {
namespace {

std::string num(double v) {
  std::ostringstream o;
  o.precision(6);
  o << v;
  return o.str();
}

double number_of(const toml::node& n, bool& ok) {
  ok = true;
  if (n.is_integer()) return static_cast<double>(n.as_integer()->get());
  if (n.is_floating_point()) return n.as_floating_point()->get();
  ok = false;
  return 0.0;
}

std::string qualified(const std::string& table, const std::string& key) { return table.empty() ? key : table + "." + key; }

// "expected a number in [1, 1000] N/m, got 0.5"
std::string expected(const Range& r, const std::string& unit, double got) {
  const std::string range = r.text();
  return "expected a number " + (range[0] == '[' || range[0] == '(' ? "in " + range : range) +
         (unit.empty() || unit == "1" ? "" : " " + unit) + ", got " + num(got);
}

}  // namespace

bool Range::admits(double v) const {
  if (!std::isfinite(v)) return false;
  if (lo_open ? !(v > lo) : !(v >= lo)) return false;
  return hi_open ? v < hi : v <= hi;
}

std::string Range::text() const {
  const bool l = std::isfinite(lo), h = std::isfinite(hi);
  if (l && h) return std::string(lo_open ? "(" : "[") + num(lo) + ", " + num(hi) + (hi_open ? ")" : "]");
  if (l) return std::string(lo_open ? "> " : ">= ") + num(lo);
  if (h) return std::string(hi_open ? "< " : "<= ") + num(hi);
  return "finite";
}

Schema::Key& Schema::add(Key k) {
  if (find(k.name)) throw std::logic_error("schema " + table_ + ": key " + k.name + " declared twice");
  keys_.push_back(std::move(k));
  return keys_.back();
}

const Schema::Key* Schema::find(const std::string& key) const {
  for (const Key& k : keys_)
    if (k.name == key) return &k;
  return nullptr;
}

Schema& Schema::number(const std::string& key, double* field, const std::string& unit, const std::string& doc, Range r) {
  Key k{key, "number", unit, doc, r, true, true, {}, {}, {}, {}};
  const std::string where = qualified(table_, key);
  k.read = [=](CheckedTable& t, const toml::node* n) {
    bool ok;
    const double v = number_of(*n, ok);
    if (!ok) t.fail(n, key, "expected a number" + (unit.empty() ? "" : " in " + unit));
    if (!r.admits(v)) t.fail(n, key, expected(r, unit, v));
    *field = v;
  };
  k.set = [=](double v) {
    if (!r.admits(v)) throw InputError(where + ": " + expected(r, unit, v));
    *field = v;
  };
  k.get = [=] { return *field; };
  k.echo = [=] { return nlohmann::json(*field); };
  add(std::move(k));
  return *this;
}

Schema& Schema::optional_number(const std::string& key, std::optional<double>* field, const std::string& unit,
                                const std::string& doc, Range r) {
  Key k{key, "number (optional)", unit, doc, r, true, true, {}, {}, {}, {}};
  const std::string where = qualified(table_, key);
  k.read = [=](CheckedTable& t, const toml::node* n) {
    bool ok;
    const double v = number_of(*n, ok);
    if (!ok) t.fail(n, key, "expected a number" + (unit.empty() ? "" : " in " + unit));
    if (!r.admits(v)) t.fail(n, key, expected(r, unit, v));
    *field = v;
  };
  k.set = [=](double v) {
    if (!r.admits(v)) throw InputError(where + ": " + expected(r, unit, v));
    *field = v;
  };
  k.get = [=] { return field->value_or(std::nan("")); };
  k.echo = [=] { return *field ? nlohmann::json(**field) : nlohmann::json(nullptr); };
  add(std::move(k));
  return *this;
}

Schema& Schema::integer(const std::string& key, int* field, const std::string& doc, long lo, long hi) {
  Key k{key, "integer", "", doc, {static_cast<double>(lo), static_cast<double>(hi)}, true, true, {}, {}, {}, {}};
  const std::string where = qualified(table_, key);
  k.read = [=](CheckedTable& t, const toml::node* n) {
    if (!n->is_integer()) t.fail(n, key, "expected an integer");
    const auto v = n->as_integer()->get();
    if (v < lo || v > hi) t.fail(n, key, "expected an integer from " + std::to_string(lo) + " to " + std::to_string(hi) + ", got " + std::to_string(v));
    *field = static_cast<int>(v);
  };
  k.set = [=](double v) {
    if (!(v == std::floor(v) && v >= lo && v <= hi))
      throw InputError(where + ": expected an integer from " + std::to_string(lo) + " to " + std::to_string(hi) + ", got " + num(v));
    *field = static_cast<int>(v);
  };
  k.get = [=] { return static_cast<double>(*field); };
  k.echo = [=] { return nlohmann::json(*field); };
  add(std::move(k));
  return *this;
}

Schema& Schema::count(const std::string& key, std::int64_t* field, const std::string& doc, long long lo, long long hi) {
  Key k{key, "integer", "", doc, {static_cast<double>(lo), static_cast<double>(hi)}, true, true, {}, {}, {}, {}};
  const std::string where = qualified(table_, key);
  k.read = [=](CheckedTable& t, const toml::node* n) {
    if (!n->is_integer()) t.fail(n, key, "expected an integer");
    const auto v = n->as_integer()->get();
    if (v < lo || v > hi) t.fail(n, key, "expected an integer from " + std::to_string(lo) + " to " + std::to_string(hi) + ", got " + std::to_string(v));
    *field = v;
  };
  k.set = [=](double v) {
    if (!(v == std::floor(v) && v >= static_cast<double>(lo) && v <= static_cast<double>(hi)))
      throw InputError(where + ": expected an integer from " + std::to_string(lo) + " to " + std::to_string(hi) + ", got " + num(v));
    *field = static_cast<std::int64_t>(v);
  };
  k.get = [=] { return static_cast<double>(*field); };
  k.echo = [=] { return nlohmann::json(*field); };
  add(std::move(k));
  return *this;
}

Schema& Schema::seed(const std::string& key, std::uint64_t* field, const std::string& doc) {
  Key k{key, "integer", "", doc, {0.0, 9007199254740991.0}, false, true, {}, {}, {}, {}};
  k.read = [=](CheckedTable& t, const toml::node* n) {
    if (!n->is_integer()) t.fail(n, key, "expected an integer");
    const auto v = n->as_integer()->get();
    if (v < 0 || v >= (1ll << 53)) t.fail(n, key, "expected an integer from 0 to 2^53 - 1, got " + std::to_string(v));
    *field = static_cast<std::uint64_t>(v);
  };
  k.echo = [=] { return nlohmann::json(*field); };
  add(std::move(k));
  return *this;
}

Schema& Schema::boolean(const std::string& key, bool* field, const std::string& doc) {
  Key k{key, "boolean", "", doc, {}, false, true, {}, {}, {}, {}};
  k.read = [=](CheckedTable& t, const toml::node* n) {
    if (!n->is_boolean()) t.fail(n, key, "expected true or false");
    *field = n->as_boolean()->get();
  };
  k.echo = [=] { return nlohmann::json(*field); };
  add(std::move(k));
  return *this;
}

Schema& Schema::choice(const std::string& key, std::string* field, const std::vector<std::string>& allowed,
                       const std::string& doc) {
  std::string list;
  for (const auto& a : allowed) list += (list.empty() ? "" : " | ") + a;
  Key k{key, "one of " + list, "", doc, {}, false, true, {}, {}, {}, {}};
  k.read = [=](CheckedTable& t, const toml::node* n) {
    if (!n->is_string()) t.fail(n, key, "expected a string, one of " + list);
    const std::string v = n->as_string()->get();
    if (std::find(allowed.begin(), allowed.end(), v) == allowed.end())
      t.fail(n, key, "expected one of " + list + ", got '" + v + "'");
    *field = v;
  };
  k.echo = [=] { return nlohmann::json(*field); };
  add(std::move(k));
  return *this;
}

Schema& Schema::numbers(const std::string& key, std::vector<double>* field, const std::string& unit,
                        const std::string& doc, Range r) {
  Key k{key, "list of numbers", unit, doc, r, false, true, {}, {}, {}, {}};
  k.read = [=](CheckedTable& t, const toml::node* n) {
    const toml::array* a = n->as_array();
    if (!a || a->empty()) t.fail(n, key, "expected a list of numbers in " + unit);
    std::vector<double> v;
    for (const auto& e : *a) {
      bool ok;
      const double x = number_of(e, ok);
      if (!ok || !r.admits(x)) t.fail(n, key, "expected a list of numbers " + r.text() + " " + unit);
      v.push_back(x);
    }
    *field = std::move(v);
  };
  k.echo = [=] { return nlohmann::json(*field); };
  add(std::move(k));
  return *this;
}

Schema& Schema::vec3(const std::string& key, Vec3* field, const std::string& unit, const std::string& doc, double max_norm) {
  Key k{key, "[x, y, z]", unit, doc, {}, false, true, {}, {}, {}, {}};
  k.read = [=](CheckedTable& t, const toml::node* n) {
    const toml::array* a = n->as_array();
    if (!a || a->size() != 3) t.fail(n, key, "expected three numbers [x, y, z] in " + unit);
    Vec3 v;
    for (int i = 0; i < 3; ++i) {
      bool ok;
      v(i) = number_of(*a->get(i), ok);
      if (!ok || !std::isfinite(v(i))) t.fail(n, key, "expected three finite numbers [x, y, z] in " + unit);
    }
    if (!(v.norm() <= max_norm)) t.fail(n, key, "expected a length of at most " + num(max_norm) + " " + unit);
    *field = v;
  };
  k.echo = [=] { return nlohmann::json{field->x(), field->y(), field->z()}; };
  add(std::move(k));
  return *this;
}

Schema& Schema::mechanisms(MechanismSettings* m, bool crushing_key) {
  const auto& c = mechanism_catalogue();
  auto names = [](const auto& list) {
    std::vector<std::string> out;
    for (const auto& e : list) out.push_back(e.name);
    return out;
  };
  const std::size_t first = keys_.size();
  choice("normal_law", &m->normal_law, names(c.normal_laws), "the normal contact law (docs/mechanisms.md)");
  choice("rolling_law", &m->rolling_law, names(c.rolling_laws), "rolling resistance at contacts");
  choice("crush_criterion", &m->crush_criterion, names(c.strength_laws), "the strength law of crushing");
  number("min_fragment_r_eq_m", &m->min_fragment_r_eq_m, "m", "rocks with a smaller r_eq never split", Range::non_negative());
  integer("crush_check_every", &m->crush_check_every, "steps between strength checks", 1, 1000000);
  seed("strength_seed", &m->strength_seed, "seeds per-rock random strengths (Weibull quantiles, by rock id)");
  for (const ParamSpec& p : c.all_params()) {
    const Range r{p.min, p.max, p.min_open, p.max_open};
    number(p.key, &m->params[p.key], p.unit, p.doc, r);
    Key& k = keys_.back();
    const std::string key = p.key;
    auto read = k.read;
    k.read = [=](CheckedTable& t, const toml::node* n) {
      read(t, n);
      m->given.insert(key);
    };
    auto set = k.set;
    k.set = [=](double v) {
      set(v);
      m->given.insert(key);
    };
  }
  for (std::size_t i = first; i < keys_.size(); ++i) {  // documented once, in their own section
    keys_[i].echoed = false;
    keys_[i].doc = "[mechanism] " + keys_[i].doc;
  }
  if (crushing_key) {  // its default differs between configs, so it is documented with each
    boolean("crushing", &m->crushing, "rocks break into four when their strength is exceeded");
    keys_.back().echoed = false;
  }
  groups_.push_back({"mechanisms", [m] { return to_json(*m); }});
  checks_.push_back([m](CheckedTable& t) {
    // A parameter given for a mechanism that is not chosen: an error at that key's line.
    try {
      validate(*m);
    } catch (const InputError& e) {
      const std::string what = e.what();
      const std::string key = what.substr(0, what.find(':'));
      t.fail(t.has(key) ? t.node(key) : nullptr, key, what.substr(std::min(what.size(), key.size() + 2)));
    }
  });
  return *this;
}

void Schema::read(CheckedTable& t) const {
  for (const Key& k : keys_)
    if (const toml::node* n = t.node(k.name)) k.read(t, n);
  for (const auto& check : checks_) check(t);
}

void Schema::set(const std::string& key, double value) const {
  const Key* k = find(key);
  if (!k) throw InputError(qualified(table_, key) + ": unknown key");
  if (!k->numeric || !k->set) throw InputError(qualified(table_, key) + ": not a numeric setting");
  k->set(value);
}

double Schema::get(const std::string& key) const {
  const Key* k = find(key);
  if (!k || !k->numeric || !k->get) throw InputError(qualified(table_, key) + ": not a numeric setting");
  return k->get();
}

bool Schema::has(const std::string& key) const { return find(key) != nullptr; }
bool Schema::numeric(const std::string& key) const {
  const Key* k = find(key);
  return k && k->numeric && k->set;
}

nlohmann::json Schema::echo() const {
  nlohmann::json j = nlohmann::json::object();
  for (const Key& k : keys_)
    if (k.echoed) j[k.name] = k.echo();
  for (const auto& [name, f] : groups_) j[name] = f();
  return j;
}

std::vector<Schema::KeyDoc> Schema::docs() const {
  std::vector<KeyDoc> out;
  for (const Key& k : keys_) {
    const nlohmann::json v = k.echo();
    std::string def;
    if (v.is_null())
      def = "(unset)";
    else if (v.is_number_float())
      def = num(v.get<double>());
    else if (v.is_array() && !v.empty() && v[0].is_number()) {
      for (const auto& x : v) def += (def.empty() ? "[" : ", ") + num(x.get<double>());
      def += "]";
    } else
      def = v.dump();
    out.push_back({k.name, k.type, def, k.unit, k.numeric || k.type == "list of numbers" ? k.range.text() : "", k.doc});
  }
  return out;
}

std::string markdown_reference(const std::vector<const Schema*>& schemas, const std::vector<std::string>& intros) {
  std::ostringstream o;
  std::vector<Schema::KeyDoc> mechanism_keys;
  auto row = [&](const Schema::KeyDoc& d, const std::string& doc) {
    o << "| `" << d.key << "` | " << d.type << " | `" << d.default_value << "` | " << d.unit << " | " << d.range << " | "
      << doc << " |\n";
  };
  for (std::size_t i = 0; i < schemas.size(); ++i) {
    const Schema& s = *schemas[i];
    o << "## `[" << s.table() << "]`\n\n" << (i < intros.size() ? intros[i] : "") << "\n\n";
    o << "| key | type | default | unit | range | meaning |\n|---|---|---|---|---|---|\n";
    bool has_mechanisms = false;
    for (const auto& d : s.docs()) {
      if (d.doc.rfind("[mechanism] ", 0) == 0) {
        has_mechanisms = true;
        if (std::none_of(mechanism_keys.begin(), mechanism_keys.end(), [&](const auto& m) { return m.key == d.key; }))
          mechanism_keys.push_back(d);
        continue;
      }
      row(d, d.doc);
    }
    if (has_mechanisms) o << "\nand every mechanism key (below).\n";
    o << "\n";
  }
  if (!mechanism_keys.empty()) {
    o << "## Mechanism keys\n\nSettable in `[hummel]`, `[crush_test]` and a scene's `[mechanisms]` (docs/mechanisms.md).\n"
         "A parameter of a mechanism that is not chosen is refused.\n\n"
         "| key | type | default | unit | range | meaning |\n|---|---|---|---|---|---|\n";
    for (const auto& d : mechanism_keys) row(d, d.doc.substr(12));
  }
  return o.str();
}

}  // namespace ballast::sim::config
