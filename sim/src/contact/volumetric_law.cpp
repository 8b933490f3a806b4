// Eliáš's volumetric contact law (docs: ../shared/docs/physics.md, sim/README.md).
//
// Per real contact (a, b), with n the unit normal from a to b:
//   F_n = k_v V_o, acting at the overlap centroid c_o, on b along +n (a gets the opposite);
//   n ⟂ the least-squares plane through the surface-crossing segments (weighted by length), or the
//     facet's plane normal when one body is a wall facet;
//   F_s (on b): the previous step's F_s rotated with the normal's change and the mean spin about it,
//     projected on the tangent plane, then F_s -= k_s Δu_s with Δu_s the tangential displacement of
//     b relative to a at c_o during the last step; |F_s| <= F_n tan φ (Coulomb).
// Each contact's state lives in its own record, so contacts never influence each other.
#include <Eigen/Eigenvalues>
#include <cmath>

#include "ballast/sim/stages.h"

namespace ballast::sim {
namespace {

// Cross-section of a contact from its crossing loop, estimated: A = 2π sqrt(λ1 λ2) / perimeter, with
// λ1 ≤ λ2 the in-plane second moments of the loop (exact for a circle, +5 % for a square). The patch's
// squared radius of gyration about its weakest in-plane axis is λ2 / (2 perimeter) (exact for a circle
// and a square: a loop's second moment per length is twice its area's per area). Used only to bound
// the time step.
struct PatchEstimate {
  double area_m2 = 0.0, gyration_m2 = 0.0;
};
PatchEstimate loop_patch(const std::vector<CrossingSegment>& segs) {
  double total = 0.0;
  Vec3 first = Vec3::Zero();
  for (const auto& s : segs) {
    const double l = (s.b - s.a).norm();
    total += l;
    first += l * 0.5 * (s.a + s.b);
  }
  if (!(total > 0.0)) return {};
  const Vec3 c = first / total;
  Mat3 cov = Mat3::Zero();
  for (const auto& s : segs) {
    const double l = (s.b - s.a).norm();
    const Vec3 p = s.a - c, q = s.b - c;
    cov += l * ((p * p.transpose() + q * q.transpose()) / 3.0 + (p * q.transpose() + q * p.transpose()) / 6.0);
  }
  Eigen::SelfAdjointEigenSolver<Mat3> eig;
  eig.computeDirect(cov, Eigen::EigenvaluesOnly);
  const Vec3 ev = eig.eigenvalues().cwiseMax(0.0);
  return {2.0 * M_PI * std::sqrt(ev(1) * ev(2)) / total, 0.5 * ev(2) / total};
}

Vec3 rotate_from_to(const Vec3& v, const Vec3& from, const Vec3& to) {
  const Vec3 axis = from.cross(to);
  const double s = axis.norm(), c = from.dot(to);
  if (s < 1e-15) return c > 0 ? v : -v;
  return Eigen::AngleAxisd(std::atan2(s, c), axis / s) * v;
}

class VolumetricLaw final : public Stage {
 public:
  const char* name() const override { return "contact law"; }

  void run(Simulation& sim) override {
    World& w = sim.world();
    const double dt = w.dt_s;
    const bool areas = sim.estimate_areas;
    const int nc = static_cast<int>(w.contacts.size());
    const bool ordered = static_cast<int>(w.contact_order.size()) == nc;
    friction_.assign(nc, 0.0);
#pragma omp parallel for schedule(dynamic, 16) if (nc > 256)
    for (int k = 0; k < nc; ++k) {
      const int c = ordered ? w.contact_order[k] : k;
      friction_[c] = update(w, w.contacts[c], dt, areas);
    }
    double dissipated = 0.0;
    for (double f : friction_) dissipated += f;  // fixed order
    w.energy.friction_J += dissipated;
  }

 private:
  static void reset(Contact& c) {
    c.real = false;
    c.volume_m3 = 0.0;
    c.force_on_b.setZero();
    c.area_m2 = 0.0;
    c.patch_gyration_m2 = 0.0;
    c.sliding = false;
    c.state.shear_N.setZero();
    c.state.normal.setZero();
    c.state.normal_force_N = 0.0;
    c.state.normal_energy_J = 0.0;
  }

  // Returns the energy dissipated by sliding in this step (J).
  static double update(World& w, Contact& c, double dt, bool areas) {
    const Body &A = w.bodies[c.a], &B = w.bodies[c.b];
    const Placement &PA = w.placements[c.a], &PB = w.placements[c.b];
    if (!PA.bounds.overlaps(PB.bounds)) {
      reset(c);
      return 0.0;
    }
    thread_local Overlap ov;
    const bool hit = intersect(PA.view(*A.shape), PB.view(*B.shape), ov, IntersectionHint{c.state.separating_plane});
    c.state.separating_plane = ov.separating_plane;
    if (!hit) {
      reset(c);
      return 0.0;
    }
    Vec3 n;
    if (B.facet)
      n = -(B.q * B.facet_normal_local);
    else if (A.facet)
      n = A.q * A.facet_normal_local;
    else
      n = fit_contact_normal(ov.crossings, B.x - A.x);
    const PairLaw& law = w.materials.pair(A.material, B.material);
    const Vec3 p = ov.centroid;
    const double fn = law.kv_N_m3 * ov.volume;

    // Relative velocity of b's material to a's at the contact point, over the last step.
    const Vec3 vrel = (B.v + B.w.cross(p - B.x)) - (A.v + A.w.cross(p - A.x));
    const Vec3 du = vrel * dt;
    const double approach = -du.dot(n);

    ContactState& s = c.state;
    Vec3 fs = Vec3::Zero();
    if (s.normal.squaredNorm() > 0.0) {
      fs = rotate_from_to(s.shear_N, s.normal, n);
      const double twist = 0.5 * (A.w + B.w).dot(n) * dt;
      fs = Eigen::AngleAxisd(twist, n) * fs;
      fs -= fs.dot(n) * n;
    }
    fs -= law.ks_N_m * (du - du.dot(n) * n);
    double dissipated = 0.0;
    const double fmax = fn * law.tan_friction;
    const double f = fs.norm();
    c.sliding = f > fmax;
    if (c.sliding) {
      if (law.ks_N_m > 0.0) dissipated = (f - fmax) * fmax / law.ks_N_m;
      fs *= f > 0.0 ? fmax / f : 0.0;
    }
    s.normal_energy_J += 0.5 * (s.normal_force_N + fn) * approach;
    s.normal_force_N = fn;
    s.shear_N = fs;
    s.normal = n;

    c.real = true;
    c.volume_m3 = ov.volume;
    c.point = p;
    c.force_on_b = fn * n + fs;
    const PatchEstimate patch = areas ? loop_patch(ov.crossings) : PatchEstimate{};
    c.area_m2 = patch.area_m2;
    c.patch_gyration_m2 = patch.gyration_m2;
    return dissipated;
  }

  std::vector<double> friction_;
};

}  // namespace

std::unique_ptr<Stage> make_volumetric_law() { return std::make_unique<VolumetricLaw>(); }

}  // namespace ballast::sim
