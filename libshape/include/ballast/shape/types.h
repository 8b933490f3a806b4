// Basic geometric types shared by the whole library. Lengths are in metres unless a name says otherwise.
#pragma once
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <stdexcept>
#include <string>

namespace ballast {

using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;
using Quat = Eigen::Quaterniond;

// The closed half-space n·x <= d with |n| = 1; n points out of the solid it bounds.
struct Plane {
  Vec3 n = Vec3::UnitZ();
  double d = 0.0;
  double signed_distance(const Vec3& x) const { return n.dot(x) - d; }
};

struct Aabb {
  Vec3 lo = Vec3::Constant(std::numeric_limits<double>::infinity());
  Vec3 hi = Vec3::Constant(-std::numeric_limits<double>::infinity());
  void extend(const Vec3& p) { lo = lo.cwiseMin(p); hi = hi.cwiseMax(p); }
  bool overlaps(const Aabb& o) const { return (lo.array() <= o.hi.array()).all() && (o.lo.array() <= hi.array()).all(); }
  Vec3 size() const { return hi - lo; }
  double diagonal() const { return (hi - lo).norm(); }
};

// Every geometric failure (bad input, impossible construction) is reported with this exception;
// the message names what was wrong and where, in one line.
class GeometryError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace ballast
