#include <Eigen/Eigenvalues>
#include <cmath>

#include "ballast/sim/crushing.h"

namespace ballast::sim {

Mat3 particle_stress(const World& w, int i) {
  const Body& b = w.bodies[i];
  Mat3 s = Mat3::Zero();
  if (static_cast<int>(w.contact_start.size()) != static_cast<int>(w.bodies.size()) + 1) return s;
  for (int r = w.contact_start[i]; r < w.contact_start[i + 1]; ++r) {
    const Contact& c = w.contacts[w.contact_refs[r] >> 1];
    if (!c.real) continue;
    const Vec3 f = (w.contact_refs[r] & 1) ? c.force_on_b : Vec3(-c.force_on_b);
    const Vec3 arm = c.point - b.x;
    const Mat3 fx = f * arm.transpose();
    s += 0.5 * (fx + fx.transpose());
  }
  return s / b.shape->local.volume();
}

double von_mises(const Mat3& s) {
  const double a = s(0, 0) - s(1, 1), b = s(1, 1) - s(2, 2), c = s(2, 2) - s(0, 0);
  return std::sqrt(0.5 * (a * a + b * b + c * c) + 3.0 * (s(0, 1) * s(0, 1) + s(1, 2) * s(1, 2) + s(0, 2) * s(0, 2)));
}

std::vector<ConvexPolyhedron> split_in_four(const ConvexPolyhedron& rock, const Vec3& centre, const Mat3& sigma) {
  Eigen::SelfAdjointEigenSolver<Mat3> eig(sigma);  // ascending: col 0 = e_III, col 2 = e_I
  const Vec3 eI = eig.eigenvectors().col(2), eIII = eig.eigenvectors().col(0);
  const Vec3 n1 = (eI + eIII).normalized(), n2 = (eI - eIII).normalized();
  std::vector<ConvexPolyhedron> out;
  const auto [a, b] = rock.cut({n1, n1.dot(centre)});
  if (!a || !b) return {};
  for (const auto* half : {&*a, &*b}) {
    const auto [c, d] = half->cut({n2, n2.dot(centre)});
    if (!c || !d) return {};
    out.push_back(*c);
    out.push_back(*d);
  }
  return out;
}

}  // namespace ballast::sim
