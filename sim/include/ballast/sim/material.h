// Materials and the contact parameters of a pair of materials.
//
// Units: density kg/m^3, normal volumetric stiffness k_v N/m^3 (force per overlap volume), shear
// stiffness k_s N/m, friction angle in degrees. A pair without an explicit entry combines its two
// materials in series, as Yade does: k = k1 k2 / (k1 + k2) for k_v and k_s (so two equal materials
// give half of each), and the smaller friction angle. An explicit pair entry overrides that.
#pragma once
#include <string>
#include <vector>

namespace ballast::sim {

struct Material {
  std::string name = "rock";
  double density_kg_m3 = 2700.0;
  double kv_N_m3 = 1e10;
  double ks_N_m = 4e5;
  double friction_deg = 30.96;  // atan(0.6)
  bool crushable = true;        // read by the crushing stage; walls and plates are false
};

struct PairLaw {
  double kv_N_m3 = 0.0;
  double ks_N_m = 0.0;
  double friction_deg = 0.0;
  double tan_friction = 0.0;
};

class MaterialTable {
 public:
  // Validates (density > 0, k_v > 0, k_s >= 0, friction in [0, 90)); the message names `where`.
  int add(const Material& m, const std::string& where = "material");
  void set_pair(int a, int b, double kv_N_m3, double ks_N_m, double friction_deg, const std::string& where = "pair");
  const PairLaw& pair(int a, int b) const { return pairs_[static_cast<size_t>(a) * materials_.size() + b]; }
  const Material& operator[](int i) const { return materials_[i]; }
  int size() const { return static_cast<int>(materials_.size()); }
  int find(const std::string& name) const;  // -1 if absent
  bool explicit_pair(int a, int b) const { return explicit_[static_cast<size_t>(a) * materials_.size() + b]; }
  double max_kv() const;

 private:
  void rebuild();
  std::vector<Material> materials_;
  std::vector<PairLaw> pairs_;
  std::vector<char> explicit_;
  std::vector<PairLaw> overrides_;  // per explicit pair, kept across rebuilds
  std::vector<std::pair<int, int>> override_keys_;
};

void validate_pair_values(double kv_N_m3, double ks_N_m, double friction_deg, const std::string& where);

}  // namespace ballast::sim
