// Elastic–plastic rolling resistance (the spring part of Ai et al. 2011's EPSD model, as LIGGGHTS'
// rolling_friction epsd2): each contact keeps a rolling torque M on b (a gets −M) in the tangent
// plane; every step M is carried to the new normal, loses its component along the normal (twisting is
// not resisted), and changes by −k_r Δθ_t, Δθ_t the relative rotation of b about tangent axes during the
// step; |M| is capped at μ_r r F_n. k_r = ratio k_s r², r = r_a r_b / (r_a + r_b) from the r_eq of the
// two bodies (a wall counts as infinitely large). Energy: |M|² / (2 k_r) stored; the excess over the cap
// dissipated as for Coulomb sliding. Per-contact state: M (three slots).
#include <cmath>

#include "../entries.h"

namespace ballast::sim {
namespace {

Vec3 rotate_from_to(const Vec3& v, const Vec3& from, const Vec3& to) {
  const Vec3 axis = from.cross(to);
  const double s = axis.norm(), c = from.dot(to);
  if (s < 1e-15 || 1.0 + c < 1e-12) return c > 0 ? v : -v;
  return c * v + axis.cross(v) + axis * (axis.dot(v) / (1.0 + c));
}

class ElasticPlasticRolling final : public RollingLaw {
 public:
  ElasticPlasticRolling(double mu, double ratio) : mu_(mu), ratio_(ratio) {}
  const char* name() const override { return "elastic-plastic"; }
  int state_slots() const override { return 3; }
  double stiffness_Nm(double r, double ks) const override { return ratio_ * ks * r * r; }
  double stored_J(const double* st, double r, double ks) const override {
    const double kr = stiffness_Nm(r, ks);
    const Vec3 M(st[0], st[1], st[2]);
    return kr > 0.0 ? 0.5 * M.squaredNorm() / kr : 0.0;
  }
  RollingOutput torque(const RollingInput& in, double* st) const override {
    const Vec3& n = in.normal;
    Vec3 M(st[0], st[1], st[2]);
    if (in.previous_normal.squaredNorm() > 0.0) M = rotate_from_to(M, in.previous_normal, n);
    M -= M.dot(n) * n;
    const double kr = stiffness_Nm(in.radius_m, in.ks_N_m);
    const Vec3 dtheta = in.rotation_rad - in.rotation_rad.dot(n) * n;
    M -= kr * dtheta;
    RollingOutput out;
    const double cap = mu_ * in.radius_m * in.normal_force_N, m = M.norm();
    if (m > cap) {
      if (kr > 0.0) out.dissipated_J = (m - cap) * cap / kr;
      M *= m > 0.0 ? cap / m : 0.0;
    }
    st[0] = M.x();
    st[1] = M.y();
    st[2] = M.z();
    out.torque_on_b_Nm = M;
    out.stored_J = kr > 0.0 ? 0.5 * M.squaredNorm() / kr : 0.0;
    return out;
  }

 private:
  double mu_, ratio_;
};

}  // namespace

MechanismEntry<RollingLaw> elastic_plastic_rolling_law() {
  const double inf = std::numeric_limits<double>::infinity();
  return {"elastic-plastic",
          "rolling torque -k_r (relative rotation about tangent axes), capped at mu_r r F_n; k_r = ratio k_s r^2",
          {{"rolling_friction", 0.05, "1", "mu_r: the cap of the rolling torque over r F_n", 0.0, inf, false, false},
           {"rolling_stiffness_ratio", 1.0, "1", "k_r / (k_s r^2)", 0.0, inf, true, false}},
          [](const ParamValues& p) {
            return std::make_shared<ElasticPlasticRolling>(p.at("rolling_friction"), p.at("rolling_stiffness_ratio"));
          }};
}

}  // namespace ballast::sim
