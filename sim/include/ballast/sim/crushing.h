// Crushing (Eliáš 2014, seed eq. 2): a rock breaks into exactly four pieces when the von Mises stress
// of its particle stress exceeds its strength.
//
// Particle stress: σ = (1/V) Σ_contacts sym(f ⊗ (c − x)), f the contact force on the rock, c the
// contact point, x the centroid. Sign convention: tension positive, so a squeezed rock has negative
// principal stresses; σ_I ≥ σ_II ≥ σ_III algebraically. The criterion uses σ_vM (sign-free).
// Strength: a StrengthLaw (mechanisms/strength_law.h) chosen by the config key `crush_criterion`:
// the seed's f_t = f_0 / r_eq with f_0 in Pa·m (Yade's `strength` is in Pa·mm: f_0[Pa·m] = strength /
// 1000) by default, or Weibull, Mohr–Coulomb or a size-effect exponent (sim/src/mechanisms/strength/).
// Split: two planes through the centroid with normals (e_I ± e_III)/√2 (both contain e_II); the four
// pieces keep mass and volume exactly, move with the parent's rigid-body velocity field (so linear and
// angular momentum are conserved), and the parent's contacts are dropped and found again. Rocks whose
// r_eq is below `min_r_eq_m` (or whose material is not crushable) never split.
#pragma once
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "ballast/sim/engine.h"

namespace ballast::sim {

class StrengthLaw;

struct CrushSettings {
  std::shared_ptr<const StrengthLaw> strength;  // null: the seed's law with f_0 = 7.5e4 Pa·m
  double min_r_eq_m = 0.003;  // rocks smaller than this never split
  int every = 1;              // steps between checks
};

struct BreakEvent {
  double time_s = 0.0;
  std::int64_t step = 0;
  std::int64_t parent = -1;
  std::vector<std::int64_t> fragments;
  std::vector<double> fragment_volumes_m3;
  double parent_volume_m3 = 0.0, parent_r_eq_m = 0.0;
  double von_mises_Pa = 0.0, strength_Pa = 0.0;
  Vec3 principal_Pa = Vec3::Zero();  // σ_I ≥ σ_II ≥ σ_III
};

// Particle stress of body i from its real contacts this step (Pa).
Mat3 particle_stress(const World& w, int i);
double von_mises(const Mat3& sigma);

// The four pieces of `rock` (world coordinates) cut by the planes through `centre` with normals
// (e_I ± e_III)/√2; empty if a piece would be degenerate.
std::vector<ConvexPolyhedron> split_in_four(const ConvexPolyhedron& rock, const Vec3& centre, const Mat3& sigma);

class CrushingStage;
// "crushing": inserted before "integrate". Its events are kept in order of occurrence.
std::unique_ptr<Stage> make_crushing(const CrushSettings& settings, std::vector<BreakEvent>* events);
void validate(const CrushSettings& s);

}  // namespace ballast::sim
