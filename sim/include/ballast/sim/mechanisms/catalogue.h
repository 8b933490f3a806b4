// Every mechanism the simulator offers, by kind, and the settings that choose among them. A config
// chooses one per kind by name (normal_law, rolling_law, crush_criterion) and sets their parameters by
// key; make_contact_model and make_crush_settings build the run's pieces from that.
//
// Adding a mechanism: one file in sim/src/mechanisms/<kind>/ that defines its class and a function
// returning its MechanismEntry, and one line in sim/src/mechanisms/catalogue.cpp (docs/mechanisms.md
// walks through the elasto-plastic normal law as the example).
#pragma once
#include <cstdint>
#include <nlohmann/json.hpp>
#include <set>
#include <string>
#include <vector>

#include "ballast/sim/crushing.h"
#include "ballast/sim/mechanisms/contact_model.h"
#include "ballast/sim/mechanisms/strength_law.h"

namespace ballast::sim {

struct MechanismCatalogue {
  std::vector<MechanismEntry<NormalLaw>> normal_laws;
  std::vector<MechanismEntry<RollingLaw>> rolling_laws;  // "none" builds a null law
  std::vector<MechanismEntry<StrengthLaw>> strength_laws;
  // Every parameter of every mechanism, each key once (keys shared by two mechanisms agree).
  std::vector<ParamSpec> all_params() const;
  const ParamSpec* param(const std::string& key) const;
};
const MechanismCatalogue& mechanism_catalogue();

// Which mechanism of each kind a run uses, their parameters, and the crushing stage's settings.
struct MechanismSettings {
  std::string normal_law = "elastic";
  std::string rolling_law = "none";
  std::string crush_criterion = "seed";
  ParamValues params;  // every parameter of every mechanism: its default unless set
  bool crushing = false;               // whether rocks break at all (the Hummel and crush tests turn it on)
  double min_fragment_r_eq_m = 0.003;  // rocks with r_eq below this never split
  int crush_check_every = 1;           // steps between strength checks
  std::uint64_t strength_seed = 1;     // seeds per-rock random strengths (Weibull)
  std::set<std::string> given;         // parameter keys set explicitly (by a config or a caller)

  MechanismSettings();
  // Sets a parameter (marking it given); throws InputError for an unknown key or a value out of range.
  void set(const std::string& key, double value);
};

// Checks the names and that no parameter was given for a mechanism that is not chosen. InputError.
void validate(const MechanismSettings& m);
// The chosen mechanisms with their parameters (only those of the chosen ones), for summaries.
nlohmann::json to_json(const MechanismSettings& m);
// Keys of the parameters the chosen mechanisms use.
std::vector<std::string> active_params(const MechanismSettings& m);

ContactModel make_contact_model(const MechanismSettings& m);
CrushSettings make_crush_settings(const MechanismSettings& m);
// Rebuilds a contact model from its names and parameters (checkpoints).
ContactModel make_contact_model(const std::string& normal, const std::string& rolling, const ParamValues& params);

}  // namespace ballast::sim
