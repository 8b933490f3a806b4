// The normal force of a contact as a function of its overlap volume (Eliáš's volumetric law and its
// variants). One law per run; each is one file in sim/src/mechanisms/normal/, registered in
// sim/src/mechanisms/catalogue.cpp.
//
// The contact law stage integrates the normal work of each contact, W += ½ (F_prev + F) δ with δ the
// normal approach of the step; the law says which fraction of this step's work is dissipated (the rest
// is stored and comes back on unloading), so the energy ledger stays exact for any law. A law with a
// clock (a viscous one) may also release part of what its contact stores without any work, as a held
// contact relaxes: that part is dissipated too.
#pragma once
#include "ballast/sim/mechanisms/mechanism.h"

namespace ballast::sim {

struct NormalInput {
  double volume_m3 = 0.0;  // overlap volume V this step
  double kv_N_m3 = 0.0;    // the pair's volumetric stiffness k_v (the loading stiffness)
  double dt_lab_s = 0.0;   // this step's duration on the laboratory's clock (dt x World::lab_time_per_s)
};

struct NormalOutput {
  double force_N = 0.0;              // F_n >= 0
  double dissipated_fraction = 0.0;  // of this step's normal work
  double released_fraction = 0.0;    // of the contact's stored normal energy (after this step's work), dissipated
};

class NormalLaw {
 public:
  virtual ~NormalLaw() = default;
  virtual const char* name() const = 0;
  // Per-contact state slots it needs (of ContactState::law_state), zero for a memoryless law.
  virtual int state_slots() const { return 0; }
  // The force for this step; may update the law's slots `state` (they start at zero for a new contact).
  virtual NormalOutput force(const NormalInput& in, double* state) const = 0;
  // The stiffest branch's k as a multiple of k_v: the time-step check and the a-priori step use it.
  virtual double stiffness_factor() const { return 1.0; }
  // A contact found already overlapping is given the energy of pressing it in elastically,
  // k_v V² / (2A); a law that dissipates part of that work stores only this fraction of it.
  virtual double stored_fraction_when_fresh() const { return 1.0; }
  // Whether the law dissipates (a non-zero dissipated_fraction or released_fraction); the energy such a contact still stores
  // when it separates is lost too (its stored energy is not a function of the overlap alone).
  virtual bool plastic() const { return false; }
};

}  // namespace ballast::sim
