// A viscoelastic volumetric normal law: the standard linear solid (Zener) written for overlap volumes,
// with its relaxation time in laboratory seconds, so that a slower test creeps more.
//
// A spring (1 − β) k_v in parallel with a Maxwell arm (a spring β k_v in series with a dashpot). With
// V_c the part of the overlap the dashpot has taken up (its creep volume, scaled by β):
//
//   F = max(0, k_v (V − V_c)),     dV_c/dt_lab = (β V − V_c) / τ
//
// A sudden overlap answers with k_v (the rock's elastic stiffness), a held one relaxes to (1 − β) k_v
// with the time constant τ (`creep_time_s`); β (`creep_fraction`) = 0 is the elastic law exactly. The
// clock is the laboratory's: each step lasts dt_lab = dt × World::lab_time_per_s (a press moving at
// v_lab is simulated at v_sim, so one simulated second stands for v_sim / v_lab seconds of the
// laboratory's; 1 outside a load test). V_c is updated implicitly (backward Euler), stable for any
// dt_lab / τ:  V_c' = (V_c + h β V) / (1 + h),  h = dt_lab / τ.
//
// Energy: the contact stores k_v / (2A) ((1 − β) V² + (β V − V_c)² / β); this step's work k_v (V − V_c) dV / A
// enters it (the contact stage integrates the work), and the dashpot's flow at constant V releases
//   ((β V − V_c)² − (β V − V_c')²) / (β (1 − β) V² + (β V − V_c)²)
// of it, which is dissipated (`released_fraction`; independent of the area A). Per-contact state: V_c.
#include "../entries.h"

#include <algorithm>

namespace ballast::sim {
namespace {

class ViscoelasticNormal final : public NormalLaw {
 public:
  ViscoelasticNormal(double tau_s, double beta) : tau_s_(tau_s), beta_(beta) {}
  const char* name() const override { return "viscoelastic"; }
  int state_slots() const override { return 1; }
  NormalOutput force(const NormalInput& in, double* state) const override {
    double& creep = state[0];
    const double v = in.volume_m3;
    if (beta_ == 0.0) return {in.kv_N_m3 * v, 0.0};
    const double h = in.dt_lab_s / tau_s_;
    const double before = beta_ * v - creep;
    creep = (creep + h * beta_ * v) / (1.0 + h);
    const double after = beta_ * v - creep;
    const double stored = beta_ * (1.0 - beta_) * v * v + before * before;
    NormalOutput out;
    out.force_N = std::max(0.0, in.kv_N_m3 * (v - creep));
    out.released_fraction = stored > 0.0 ? std::clamp((before * before - after * after) / stored, 0.0, 1.0) : 0.0;
    return out;
  }
  bool plastic() const override { return beta_ > 0.0; }

 private:
  double tau_s_, beta_;
};

}  // namespace

MechanismEntry<NormalLaw> viscoelastic_normal_law() {
  return {"viscoelastic",
          "standard linear solid on the overlap volume: F = k_v (V - V_c), dV_c/dt_lab = (beta V - V_c) / tau in the "
          "laboratory's seconds; relaxes from k_v to (1 - beta) k_v",
          {{"creep_time_s", 300.0, "s", "tau: relaxation time of a held contact, in laboratory seconds", 0.0, 1e9, true, false},
           {"creep_fraction", 0.3, "1", "beta: the part of k_v that relaxes (0: elastic)", 0.0, 0.95, false, false}},
          [](const ParamValues& p) {
            return std::make_shared<ViscoelasticNormal>(p.at("creep_time_s"), p.at("creep_fraction"));
          }};
}

}  // namespace ballast::sim
