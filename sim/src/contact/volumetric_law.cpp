// Eliáš's volumetric contact law (docs: ../shared/docs/physics.md, sim/README.md).
//
// Per real contact (a, b), with n the unit normal from a to b:
//   F_n from the overlap volume V_o by the world's normal law (mechanisms/normal_law.h; the default is
//     Eliáš's F_n = k_v V_o), acting at the overlap centroid c_o, on b along +n (a gets the opposite);
//   n ⟂ the least-squares plane through the surface-crossing segments (weighted by length), or the
//     facet's plane normal when one body is a wall facet;
//   F_s (on b): the previous step's F_s rotated with the normal's change and the mean spin about it,
//     projected on the tangent plane, then F_s -= k_s Δu_s with Δu_s the tangential displacement of
//     b relative to a at c_o during the last step; |F_s| <= F_n tan φ (Coulomb);
//   optionally a rolling torque (mechanisms/rolling_law.h).
// Each contact's state lives in its own record, so contacts never influence each other.
#include <Eigen/Eigenvalues>
#include <cmath>

#include "ballast/sim/stages.h"

namespace ballast::sim {
namespace {

// The crossing loop projected on the plane normal to n, as a fan of triangles from its length-weighted
// mean point (each segment's triangle counted unsigned, since segments come oriented arbitrarily).
ContactPatch loop_patch(const std::vector<CrossingSegment>& segs, const Vec3& n) {
  double total = 0.0;
  Vec3 mean = Vec3::Zero();
  for (const auto& s : segs) {
    const double l = (s.b - s.a).norm();
    total += l;
    mean += l * 0.5 * (s.a + s.b);
  }
  ContactPatch patch;
  if (!(total > 0.0)) return patch;
  mean /= total;
  const Mat3 P = Mat3::Identity() - n * n.transpose();
  double area = 0.0;
  Vec3 first = Vec3::Zero();
  Mat3 second = Mat3::Zero();
  for (const auto& s : segs) {
    const Vec3 p = P * (s.a - mean), q = P * (s.b - mean);
    const double t = 0.5 * std::abs(p.cross(q).dot(n));
    area += t;
    first += t / 3.0 * (p + q);
    second += t / 6.0 * (p * p.transpose() + q * q.transpose() + 0.5 * (p * q.transpose() + q * p.transpose()));
  }
  if (!(area > 0.0)) return patch;
  const Vec3 c = first / area;
  patch.area_m2 = area;
  patch.second_moment_m2 = second / area - c * c.transpose();
  return patch;
}

// The rotation taking the unit vector `from` to the unit vector `to`, applied to v (Rodrigues with
// a = from × to, c = from · to: R v = c v + a × v + a (a · v) / (1 + c); no trigonometry).
Vec3 rotate_from_to(const Vec3& v, const Vec3& from, const Vec3& to) {
  const Vec3 axis = from.cross(to);
  const double s = axis.norm(), c = from.dot(to);
  if (s < 1e-15 || 1.0 + c < 1e-12) return c > 0 ? v : -v;
  return c * v + axis.cross(v) + axis * (axis.dot(v) / (1.0 + c));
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
    placed_.assign(nc, 0.0);
    const bool plastic = w.contact_model.normal->plastic();
    if (plastic) plastic_.assign(nc, 0.0);
    if (areas) w.contact_patches.assign(nc, ContactPatch{});
#pragma omp parallel for schedule(dynamic, 16) if (nc > kParallelAboveContacts)
    for (int k = 0; k < nc; ++k) {
      if (k == 0) sim.note_team(ParallelLoop::contact_law);
      const int c = ordered ? w.contact_order[k] : k;
      friction_[c] = update(w, w.contacts[c], dt, areas ? &w.contact_patches[c] : nullptr, plastic ? &plastic_[c] : nullptr,
                            &placed_[c]);
    }
    double dissipated = 0.0, placed = 0.0;
    for (int c = 0; c < nc; ++c) {  // fixed order
      dissipated += friction_[c];
      placed += placed_[c];
    }
    w.energy.friction_J += dissipated;
    w.energy.placed_J += placed;
    if (plastic) {
      double lost = 0.0;
      for (double f : plastic_) lost += f;
      w.energy.plastic_J += lost;
    }
  }

 private:
  // The contact ends. A plastic law's energy still stored is lost (`plastic` receives it).
  static void reset(Contact& c, double* plastic) {
    if (plastic) *plastic += c.state.normal_energy_J;
    c.real = false;
    c.volume_m3 = 0.0;
    c.force_on_b.setZero();
    c.torque_on_b.setZero();
    c.sliding = false;
    c.state.shear_N.setZero();
    c.state.normal.setZero();
    c.state.normal_force_N = 0.0;
    c.state.normal_energy_J = 0.0;
    c.state.law_state.fill(0.0);
  }

  // Returns the energy dissipated by sliding (and rolling) in this step (J); a plastic normal law's
  // dissipation is added to *plastic.
  static double update(World& w, Contact& c, double dt, ContactPatch* patch, double* plastic, double* placed) {
    const Body &A = w.bodies[c.a], &B = w.bodies[c.b];
    const Placement &PA = w.placements[c.a], &PB = w.placements[c.b];
    if (!PA.bounds.overlaps(PB.bounds)) {
      reset(c, plastic);
      return 0.0;
    }
    thread_local Overlap ov;
    const bool hit = intersect(PA.view(*A.shape), PB.view(*B.shape), ov, IntersectionHint{c.state.separating_plane});
    c.state.separating_plane = ov.separating_plane;
    if (!hit) {
      reset(c, plastic);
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
    const ContactModel& model = w.contact_model;
    const Vec3 p = ov.centroid;
    ContactState& s = c.state;
    const NormalOutput normal = model.normal->force({ov.volume, law.kv_N_m3, dt * w.lab_time_per_s}, s.law_state.data() + model.normal_slot);
    const double fn = normal.force_N;

    // Relative velocity of b's material to a's at the contact point, over the last step.
    const Vec3 vrel = (B.v + B.w.cross(p - B.x)) - (A.v + A.w.cross(p - A.x));
    const Vec3 du = vrel * dt;
    const double approach = -du.dot(n);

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
    // A contact found already overlapping (bodies placed or broken into each other, or a step's first
    // penetration) starts with the work of pressing its patch A in to the volume V: k_v V² / (2 A).
    const bool fresh = !(s.normal.squaredNorm() > 0.0);
    ContactPatch measured;
    if (fresh || patch) measured = loop_patch(ov.crossings, n);
    if (patch) *patch = measured;
    if (fresh) {
      s.normal_energy_J = measured.area_m2 > 0.0 ? 0.5 * fn * ov.volume / measured.area_m2 : 0.0;
      const double kept = model.normal->stored_fraction_when_fresh();
      if (kept != 1.0) s.normal_energy_J *= kept;
      *placed = s.normal_energy_J;
    } else {
      const double work = 0.5 * (s.normal_force_N + fn) * approach;
      if (normal.dissipated_fraction > 0.0) {
        const double lost = normal.dissipated_fraction * work;
        *plastic += lost;
        s.normal_energy_J += work - lost;
      } else {
        s.normal_energy_J += work;
      }
    }
    if (plastic && normal.released_fraction > 0.0) {  // a viscous law's relaxation at constant overlap
      const double lost = normal.released_fraction * std::max(0.0, s.normal_energy_J);
      *plastic += lost;
      s.normal_energy_J -= lost;
    }
    if (model.rolling) {
      RollingInput in;
      in.normal = n;
      in.previous_normal = s.normal;
      in.rotation_rad = (B.w - A.w) * dt;
      in.normal_force_N = fn;
      in.radius_m = rolling_radius(A, B);
      in.ks_N_m = law.ks_N_m;
      const RollingOutput r = model.rolling->torque(in, s.law_state.data() + model.rolling_slot);
      c.torque_on_b = r.torque_on_b_Nm;
      dissipated += r.dissipated_J;
    }
    s.normal_force_N = fn;
    s.shear_N = fs;
    s.normal = n;

    c.real = true;
    c.volume_m3 = ov.volume;
    c.point = p;
    c.force_on_b = fn * n + fs;
    return dissipated;
  }

  std::vector<double> friction_, plastic_, placed_;
};

}  // namespace

std::unique_ptr<Stage> make_volumetric_law() { return std::make_unique<VolumetricLaw>(); }

}  // namespace ballast::sim
