#include "ballast/sim/body.h"

#include <algorithm>

#include "ballast/sim/sim_error.h"

namespace ballast::sim {

const char* to_string(BodyKind k) {
  switch (k) {
    case BodyKind::dynamic: return "dynamic";
    case BodyKind::driven: return "driven";
    case BodyKind::fixed: return "fixed";
  }
  return "?";
}

std::shared_ptr<const Shape> Shape::make(ConvexPolyhedron p) {
  auto s = std::make_shared<Shape>();
  double r = 0.0;
  for (const auto& v : p.vertices()) r = std::max(r, v.norm());
  s->circumradius = r;
  s->local = std::move(p);
  return s;
}

void Placement::update(const Body& b) {
  const auto& p = b.shape->local;
  const Mat3 R = b.rotation();
  const auto& lv = p.vertices();
  const auto& lp = p.planes();
  vertices.resize(lv.size());
  planes.resize(lp.size());
  Vec3 lo = Vec3::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
  for (size_t i = 0; i < lv.size(); ++i) {
    const Vec3 w = R * lv[i] + b.x;
    vertices[i] = w;
    lo = lo.cwiseMin(w);
    hi = hi.cwiseMax(w);
  }
  for (size_t i = 0; i < lp.size(); ++i) {
    const Vec3 n = R * lp[i].n;
    planes[i] = {n, lp[i].d + n.dot(b.x)};
  }
  bounds.lo = lo;
  bounds.hi = hi;
}

Body make_body(const ConvexPolyhedron& world_shape, int material, BodyKind kind, double density_kg_m3) {
  Mat3 R;
  Vec3 t;
  ConvexPolyhedron local = world_shape.in_principal_frame(&R, &t);
  Body b;
  b.material = material;
  b.kind = kind;
  b.mass_kg = density_kg_m3 * local.volume();
  b.inertia_kg_m2 = density_kg_m3 * local.mass().principal_moments;
  b.x = t;
  b.q = Quat(R).normalized();
  b.shape = Shape::make(std::move(local));
  if (kind == BodyKind::dynamic && !(b.mass_kg > 0.0 && (b.inertia_kg_m2.array() > 0.0).all()))
    throw InputError("a dynamic body needs a positive mass and inertia (density " + std::to_string(density_kg_m3) + ")");
  return b;
}

ConvexPolyhedron world_polyhedron(const Body& b) { return b.shape->local.transformed(b.rotation(), b.x); }

}  // namespace ballast::sim
