// The catalogue of mechanisms: one registration line per mechanism (its file defines the entry), and
// building a run's contact model and crushing settings from the chosen names and parameters.
#include "ballast/sim/mechanisms/catalogue.h"

#include <algorithm>
#include <sstream>

#include "ballast/sim/sim_error.h"
#include "entries.h"

namespace ballast::sim {
namespace {

MechanismCatalogue build() {
  MechanismCatalogue c;
  c.normal_laws.push_back(elastic_normal_law());
  c.normal_laws.push_back(elastoplastic_normal_law());
  c.normal_laws.push_back(viscoelastic_normal_law());
  c.rolling_laws.push_back({"none", "no rolling resistance (the default: polyhedra resist rolling by their shape)", {},
                            [](const ParamValues&) { return std::shared_ptr<const RollingLaw>(); }});
  c.rolling_laws.push_back(elastic_plastic_rolling_law());
  c.strength_laws.push_back(seed_strength_law());
  c.strength_laws.push_back(weibull_strength_law());
  c.strength_laws.push_back(weibull_scatter_strength_law());
  c.strength_laws.push_back(mohr_coulomb_strength_law());
  c.strength_laws.push_back(size_effect_strength_law());
  // A key declared by two mechanisms is one parameter: they must agree on it.
  std::map<std::string, ParamSpec> seen;
  auto check = [&](const std::string& mech, const std::vector<ParamSpec>& ps) {
    for (const ParamSpec& p : ps) {
      auto [it, fresh] = seen.emplace(p.key, p);
      if (!fresh && (it->second.default_value != p.default_value || it->second.unit != p.unit))
        throw std::logic_error("mechanism " + mech + " redeclares parameter " + p.key + " differently");
    }
  };
  for (const auto& e : c.normal_laws) check(e.name, e.params);
  for (const auto& e : c.rolling_laws) check(e.name, e.params);
  for (const auto& e : c.strength_laws) check(e.name, e.params);
  return c;
}

template <class Law>
const MechanismEntry<Law>& find(const std::vector<MechanismEntry<Law>>& list, const std::string& name, const char* key) {
  for (const auto& e : list)
    if (e.name == name) return e;
  std::string names;
  for (const auto& e : list) names += (names.empty() ? "" : " | ") + e.name;
  throw InputError(std::string(key) + ": expected one of " + names + ", got '" + name + "'");
}

template <class Law>
bool uses(const MechanismEntry<Law>& e, const std::string& key) {
  return std::any_of(e.params.begin(), e.params.end(), [&](const ParamSpec& p) { return p.key == key; });
}

}  // namespace

const MechanismCatalogue& mechanism_catalogue() {
  static const MechanismCatalogue c = build();
  return c;
}

std::vector<ParamSpec> MechanismCatalogue::all_params() const {
  std::vector<ParamSpec> out;
  auto add = [&](const std::vector<ParamSpec>& ps) {
    for (const ParamSpec& p : ps)
      if (std::none_of(out.begin(), out.end(), [&](const ParamSpec& q) { return q.key == p.key; })) out.push_back(p);
  };
  for (const auto& e : normal_laws) add(e.params);
  for (const auto& e : rolling_laws) add(e.params);
  for (const auto& e : strength_laws) add(e.params);
  return out;
}

const ParamSpec* MechanismCatalogue::param(const std::string& key) const {
  for (const auto& e : normal_laws)
    for (const ParamSpec& p : e.params)
      if (p.key == key) return &p;
  for (const auto& e : rolling_laws)
    for (const ParamSpec& p : e.params)
      if (p.key == key) return &p;
  for (const auto& e : strength_laws)
    for (const ParamSpec& p : e.params)
      if (p.key == key) return &p;
  return nullptr;
}

MechanismSettings::MechanismSettings() {
  for (const ParamSpec& p : mechanism_catalogue().all_params()) params[p.key] = p.default_value;
}

void MechanismSettings::set(const std::string& key, double value) {
  const ParamSpec* p = mechanism_catalogue().param(key);
  if (!p) throw InputError(key + ": not a mechanism parameter");
  if (!p->admits(value)) {
    std::ostringstream m;
    m.precision(6);
    m << key << ": expected " << p->range_text() << " (" << p->unit << "), got " << value;
    throw InputError(m.str());
  }
  params[key] = value;
  given.insert(key);
}

std::vector<std::string> active_params(const MechanismSettings& m) {
  const auto& c = mechanism_catalogue();
  std::vector<std::string> out;
  auto add = [&](const std::vector<ParamSpec>& ps) {
    for (const ParamSpec& p : ps)
      if (std::find(out.begin(), out.end(), p.key) == out.end()) out.push_back(p.key);
  };
  add(find(c.normal_laws, m.normal_law, "normal_law").params);
  add(find(c.rolling_laws, m.rolling_law, "rolling_law").params);
  if (m.crushing) add(find(c.strength_laws, m.crush_criterion, "crush_criterion").params);
  return out;
}

void validate(const MechanismSettings& m) {
  const auto& c = mechanism_catalogue();
  const auto& normal = find(c.normal_laws, m.normal_law, "normal_law");
  const auto& rolling = find(c.rolling_laws, m.rolling_law, "rolling_law");
  const auto& strength = find(c.strength_laws, m.crush_criterion, "crush_criterion");
  for (const std::string& key : m.given) {
    if (uses(normal, key) || uses(rolling, key) || uses(strength, key)) continue;
    std::string owner;  // every mechanism that declares it
    auto own = [&](const std::string& what, const std::string& name) { owner += (owner.empty() ? "" : " or ") + what + " = \"" + name + "\""; };
    for (const auto& e : c.normal_laws)
      if (uses(e, key)) own("normal_law", e.name);
    for (const auto& e : c.rolling_laws)
      if (uses(e, key)) own("rolling_law", e.name);
    for (const auto& e : c.strength_laws)
      if (uses(e, key)) own("crush_criterion", e.name);
    throw InputError(key + ": set, but it belongs to " + owner + ", none of which is chosen");
  }
  for (const auto& [key, v] : m.params) {
    const ParamSpec* p = c.param(key);
    if (p && !p->admits(v)) {
      std::ostringstream msg;
      msg.precision(6);
      msg << key << ": expected " << p->range_text() << " (" << p->unit << "), got " << v;
      throw InputError(msg.str());
    }
  }
  if (!(m.min_fragment_r_eq_m >= 0.0 && std::isfinite(m.min_fragment_r_eq_m)))
    throw InputError("min_fragment_r_eq_m: expected a non-negative length in m");
  if (m.crush_check_every < 1) throw InputError("crush_check_every: expected a positive number of steps");
  if (m.strength_seed >= (1ull << 53)) throw InputError("strength_seed: expected an integer below 2^53");
}

nlohmann::json to_json(const MechanismSettings& m) {
  nlohmann::json params = nlohmann::json::object();
  for (const std::string& k : active_params(m)) params[k] = m.params.at(k);
  nlohmann::json j = {{"normal_law", m.normal_law}, {"rolling_law", m.rolling_law}, {"crushing", m.crushing},
                      {"parameters", params}};
  if (m.crushing) {
    j["crush_criterion"] = m.crush_criterion;
    j["min_fragment_r_eq_m"] = m.min_fragment_r_eq_m;
    j["crush_check_every"] = m.crush_check_every;
    j["strength_seed"] = m.strength_seed;
    j["stress_sign"] = "tension positive: sigma = (1/V) sum sym(f x (c - x)); breaks when von Mises > strength";
  }
  return j;
}

ContactModel make_contact_model(const std::string& normal, const std::string& rolling, const ParamValues& params) {
  const auto& c = mechanism_catalogue();
  ContactModel model;
  model.normal_name = normal;
  model.rolling_name = rolling;
  model.params = params;
  model.normal = find(c.normal_laws, normal, "normal_law").make(params);
  model.rolling = find(c.rolling_laws, rolling, "rolling_law").make(params);
  model.normal_slot = 0;
  model.rolling_slot = model.normal->state_slots();
  const int used = model.rolling_slot + (model.rolling ? model.rolling->state_slots() : 0);
  if (used > kContactLawSlots)
    throw std::logic_error("contact model needs " + std::to_string(used) + " state slots, ContactState has " +
                           std::to_string(kContactLawSlots));
  return model;
}

ContactModel make_contact_model(const MechanismSettings& m) {
  validate(m);
  ParamValues used;
  const auto& c = mechanism_catalogue();
  for (const auto* ps : {&find(c.normal_laws, m.normal_law, "normal_law").params,
                         &find(c.rolling_laws, m.rolling_law, "rolling_law").params})
    for (const ParamSpec& p : *ps) used[p.key] = m.params.at(p.key);
  return make_contact_model(m.normal_law, m.rolling_law, used);
}

ContactModel ContactModel::elastic() { return make_contact_model("elastic", "none", {}); }

CrushSettings make_crush_settings(const MechanismSettings& m) {
  validate(m);
  ParamValues p = m.params;
  p["strength_seed"] = static_cast<double>(m.strength_seed);
  CrushSettings s;
  s.strength = find(mechanism_catalogue().strength_laws, m.crush_criterion, "crush_criterion").make(p);
  s.min_r_eq_m = m.min_fragment_r_eq_m;
  s.every = m.crush_check_every;
  return s;
}

}  // namespace ballast::sim
