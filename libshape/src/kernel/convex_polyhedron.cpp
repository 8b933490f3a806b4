// Construction from vertices and faces: validation (naming the first violation), canonical form
// (coplanar neighbours merged, vertices on straight edges removed), planes, bounds, mass properties.
#include "ballast/shape/convex_polyhedron.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <climits>
#include <cmath>
#include <numeric>
#include <sstream>

namespace ballast {
namespace {

std::string fmt(double x) {
  std::ostringstream s;
  s.precision(3);
  s << x;
  return s.str();
}

// Newell's method: robust normal (times twice the area) of a planar polygon.
Vec3 newell(const std::vector<Vec3>& v, std::span<const int> loop) {
  Vec3 n = Vec3::Zero();
  for (size_t i = 0; i < loop.size(); ++i) {
    const Vec3& a = v[loop[i]];
    const Vec3& b = v[loop[(i + 1) % loop.size()]];
    n += a.cross(b);
  }
  return n;
}

struct DirectedEdge {
  long long key;
  int face;
  bool operator<(const DirectedEdge& o) const { return key < o.key || (key == o.key && face < o.face); }
};

long long edge_key(int u, int v, int nv) { return static_cast<long long>(u) * nv + v; }

// Topology checks shared by validation and canonicalisation: returns the sorted directed-edge table.
std::vector<DirectedEdge> edge_table(const std::vector<std::vector<int>>& faces, int nv) {
  std::vector<DirectedEdge> edges;
  for (int f = 0; f < static_cast<int>(faces.size()); ++f)
    for (size_t k = 0; k < faces[f].size(); ++k)
      edges.push_back({edge_key(faces[f][k], faces[f][(k + 1) % faces[f].size()], nv), f});
  std::sort(edges.begin(), edges.end());
  return edges;
}

int find_face(const std::vector<DirectedEdge>& edges, long long key) {
  auto it = std::lower_bound(edges.begin(), edges.end(), DirectedEdge{key, -1});
  return (it != edges.end() && it->key == key) ? it->face : -1;
}

void check_topology(const std::vector<Vec3>& vertices, const std::vector<std::vector<int>>& faces) {
  const int nv = static_cast<int>(vertices.size());
  if (nv < 4) throw GeometryError("a polyhedron needs at least 4 vertices, got " + std::to_string(nv));
  if (faces.size() < 4) throw GeometryError("a polyhedron needs at least 4 faces, got " + std::to_string(faces.size()));
  for (int i = 0; i < nv; ++i)
    if (!vertices[i].allFinite()) throw GeometryError("vertex " + std::to_string(i) + " has a NaN or infinite coordinate");
  std::vector<int> used(nv, 0);
  for (size_t f = 0; f < faces.size(); ++f) {
    const auto& loop = faces[f];
    if (loop.size() < 3)
      throw GeometryError("face " + std::to_string(f) + " has " + std::to_string(loop.size()) + " vertices, expected at least 3");
    for (size_t k = 0; k < loop.size(); ++k) {
      if (loop[k] < 0 || loop[k] >= nv)
        throw GeometryError("face " + std::to_string(f) + " refers to vertex " + std::to_string(loop[k]) +
                            ", expected 0.." + std::to_string(nv - 1));
      for (size_t j = 0; j < k; ++j)
        if (loop[j] == loop[k])
          throw GeometryError("face " + std::to_string(f) + " uses vertex " + std::to_string(loop[k]) + " twice");
      used[loop[k]] = 1;
    }
  }
  for (int i = 0; i < nv; ++i)
    if (!used[i]) throw GeometryError("vertex " + std::to_string(i) + " is not used by any face");
  const auto edges = edge_table(faces, nv);
  for (size_t i = 0; i + 1 < edges.size(); ++i)
    if (edges[i].key == edges[i + 1].key)
      throw GeometryError("edge " + std::to_string(edges[i].key / nv) + "->" + std::to_string(edges[i].key % nv) +
                          " runs the same way in faces " + std::to_string(edges[i].face) + " and " +
                          std::to_string(edges[i + 1].face) + ": inconsistent winding or a non-manifold edge");
  for (const auto& e : edges) {
    const int u = static_cast<int>(e.key / nv), v = static_cast<int>(e.key % nv);
    if (find_face(edges, edge_key(v, u, nv)) < 0)
      throw GeometryError("edge " + std::to_string(u) + "-" + std::to_string(v) + " of face " + std::to_string(e.face) +
                          " has no neighbouring face: the surface is not closed (or faces are wound inconsistently)");
  }
  const long long euler = nv - static_cast<long long>(edges.size() / 2) + static_cast<long long>(faces.size());
  if (euler != 2)
    throw GeometryError("V - E + F = " + std::to_string(euler) + ", expected 2: the surface is not a sphere");
}

// Union-find over faces.
int root(std::vector<int>& parent, int i) {
  while (parent[i] != i) i = parent[i] = parent[parent[i]];
  return i;
}

// Merges neighbouring faces that lie in one plane (within tol) and removes vertices left on
// straight edges, so that face and vertex counts mean what a geologist means by them.
void canonicalise(std::vector<Vec3>& vertices, std::vector<std::vector<int>>& faces, double tol) {
  const int nv = static_cast<int>(vertices.size());
  const int nf = static_cast<int>(faces.size());
  std::vector<Plane> plane(nf);
  for (int f = 0; f < nf; ++f) {
    const Vec3 n = newell(vertices, faces[f]).normalized();
    double d = 0.0;
    for (int v : faces[f]) d += n.dot(vertices[v]);
    plane[f] = {n, d / faces[f].size()};
  }
  auto coplanar = [&](int f, int g) {
    if (plane[f].n.dot(plane[g].n) < 0.5) return false;
    for (int v : faces[g])
      if (std::abs(plane[f].signed_distance(vertices[v])) > tol) return false;
    for (int v : faces[f])
      if (std::abs(plane[g].signed_distance(vertices[v])) > tol) return false;
    return true;
  };
  const auto edges = edge_table(faces, nv);
  std::vector<int> parent(nf);
  std::iota(parent.begin(), parent.end(), 0);
  bool merged_any = false;
  for (const auto& e : edges) {
    const int u = static_cast<int>(e.key / nv), v = static_cast<int>(e.key % nv);
    if (u > v) continue;
    const int g = find_face(edges, edge_key(v, u, nv));
    if (g >= 0 && root(parent, e.face) != root(parent, g) && coplanar(e.face, g)) {
      parent[root(parent, e.face)] = root(parent, g);
      merged_any = true;
    }
  }
  std::vector<std::vector<int>> out;
  if (merged_any) {
    // Boundary of each group: its directed edges whose reverse lies outside the group, chained.
    std::vector<std::vector<std::pair<int, int>>> boundary(nf);
    for (const auto& e : edges) {
      const int u = static_cast<int>(e.key / nv), v = static_cast<int>(e.key % nv);
      const int g = find_face(edges, edge_key(v, u, nv));
      const int r = root(parent, e.face);
      if (g < 0 || root(parent, g) != r) boundary[r].emplace_back(u, v);
    }
    std::vector<std::vector<int>> members(nf);
    for (int f = 0; f < nf; ++f) members[root(parent, f)].push_back(f);
    for (int f = 0; f < nf; ++f) {
      if (members[f].empty()) continue;
      if (members[f].size() == 1) {
        out.push_back(faces[f]);
        continue;
      }
      auto& b = boundary[f];
      std::sort(b.begin(), b.end());
      std::vector<int> loop;
      bool closed = false;
      int cur = b.empty() ? -1 : b[0].first;
      for (size_t step = 0; step < b.size(); ++step) {
        loop.push_back(cur);
        auto it = std::lower_bound(b.begin(), b.end(), std::make_pair(cur, INT_MIN));
        if (it == b.end() || it->first != cur) break;
        cur = it->second;
        if (cur == b[0].first) { closed = true; break; }
      }
      // A chain of nearly coplanar faces can bend further than tol: merge only if the whole group
      // lies within tol of the merged polygon's plane.
      bool flat = closed && loop.size() == b.size();
      if (flat) {
        const Vec3 n = newell(vertices, loop).normalized();
        double d = 0.0;
        for (int v : loop) d += n.dot(vertices[v]);
        d /= static_cast<double>(loop.size());
        for (int g : members[f])
          for (int v : faces[g]) flat = flat && std::abs(n.dot(vertices[v]) - d) <= tol;
      }
      if (!flat) {  // a group with holes, pinches or too much bend: keep its faces as they were
        for (int g : members[f]) out.push_back(faces[g]);
      } else {
        out.push_back(std::move(loop));
      }
    }
  } else {
    out = faces;
  }
  // A vertex in fewer than three faces sits on a straight edge or inside a face: drop it.
  std::vector<int> degree(nv, 0);
  for (const auto& loop : out)
    for (int v : loop) ++degree[v];
  for (auto& loop : out)
    loop.erase(std::remove_if(loop.begin(), loop.end(), [&](int v) { return degree[v] < 3; }), loop.end());
  std::vector<int> index(nv, -1);
  std::vector<Vec3> kept;
  for (auto& loop : out)
    for (int& v : loop) {
      if (index[v] < 0) {
        index[v] = static_cast<int>(kept.size());
        kept.push_back(vertices[v]);
      }
      v = index[v];
    }
  vertices = std::move(kept);
  faces = std::move(out);
}

}  // namespace

ConvexPolyhedron ConvexPolyhedron::from_mesh(std::vector<Vec3> vertices, const std::vector<std::vector<int>>& faces) {
  check_topology(vertices, faces);
  Aabb box;
  for (const auto& v : vertices) box.extend(v);
  const double tol = kRelTol * box.diagonal();
  std::vector<std::vector<int>> loops = faces;
  canonicalise(vertices, loops, tol);
  ConvexPolyhedron p;
  p.vertices_ = std::move(vertices);
  for (const auto& loop : loops) {
    p.face_indices_.insert(p.face_indices_.end(), loop.begin(), loop.end());
    p.face_start_.push_back(static_cast<int>(p.face_indices_.size()));
  }
  p.finish(true);
  return p;
}

ConvexPolyhedron ConvexPolyhedron::restore(std::vector<Vec3> vertices, const std::vector<std::vector<int>>& faces,
                                           std::vector<Plane> planes) {
  check_topology(vertices, faces);
  if (planes.size() != faces.size()) throw GeometryError("restore: one plane per face expected");
  ConvexPolyhedron p;
  p.vertices_ = std::move(vertices);
  for (const auto& loop : faces) {
    p.face_indices_.insert(p.face_indices_.end(), loop.begin(), loop.end());
    p.face_start_.push_back(static_cast<int>(p.face_indices_.size()));
  }
  p.planes_ = std::move(planes);
  p.finish(true, true);
  return p;
}

ConvexPolyhedron ConvexPolyhedron::from_clipped(std::vector<Vec3> vertices, std::vector<std::vector<int>> faces,
                                                std::vector<Plane> face_planes) {
  // Weld the ends of edges shorter than the tolerance (rounding leaves such pairs near coincident
  // cuts), drop faces that collapsed, vertices left on straight edges, and vertices no face uses.
  // The faces keep the exact planes they were cut by: a tiny face has a well-defined plane even
  // when its few vertices no longer define one.
  Aabb box;
  for (const auto& loop : faces)
    for (int v : loop) box.extend(vertices[v]);
  const double tol = kRelTol * box.diagonal();
  std::vector<int> parent(vertices.size());
  std::iota(parent.begin(), parent.end(), 0);
  for (const auto& loop : faces)
    for (size_t k = 0; k < loop.size(); ++k) {
      const int a = loop[k], b = loop[(k + 1) % loop.size()];
      if ((vertices[a] - vertices[b]).norm() <= tol) parent[root(parent, a)] = root(parent, b);
    }
  std::vector<std::vector<int>> cleaned;
  std::vector<Plane> planes;
  std::vector<int> degree(vertices.size(), 0);
  for (size_t f = 0; f < faces.size(); ++f) {
    std::vector<int> l;
    for (int v : faces[f]) {
      const int r = root(parent, v);
      if (l.empty() || l.back() != r) l.push_back(r);
    }
    while (l.size() > 1 && l.front() == l.back()) l.pop_back();
    if (l.size() < 3) continue;
    for (int v : l) ++degree[v];
    cleaned.push_back(std::move(l));
    planes.push_back(face_planes[f]);
  }
  for (auto& loop : cleaned)
    loop.erase(std::remove_if(loop.begin(), loop.end(), [&](int v) { return degree[v] < 3; }), loop.end());
  std::vector<int> index(vertices.size(), -1);
  ConvexPolyhedron p;
  for (auto& loop : cleaned)
    for (int& v : loop) {
      if (index[v] < 0) {
        index[v] = static_cast<int>(p.vertices_.size());
        p.vertices_.push_back(vertices[v]);
      }
      v = index[v];
    }
  check_topology(p.vertices_, cleaned);
  for (const auto& loop : cleaned) {
    p.face_indices_.insert(p.face_indices_.end(), loop.begin(), loop.end());
    p.face_start_.push_back(static_cast<int>(p.face_indices_.size()));
  }
  p.planes_ = std::move(planes);
  p.finish(true, true);
  return p;
}

void ConvexPolyhedron::finish(bool validate, bool keep_planes) {
  const int nf = static_cast<int>(face_start_.size()) - 1;
  {
    const int nv = static_cast<int>(vertices_.size());
    std::vector<DirectedEdge> edges;
    edges.reserve(face_indices_.size());
    for (int f = 0; f < nf; ++f)
      for (int k = face_start_[f]; k < face_start_[f + 1]; ++k)
        edges.push_back({edge_key(face_indices_[k], face_indices_[k + 1 < face_start_[f + 1] ? k + 1 : face_start_[f]], nv), f});
    std::sort(edges.begin(), edges.end());
    face_neighbours_.resize(face_indices_.size());
    for (int f = 0; f < nf; ++f)
      for (int k = face_start_[f]; k < face_start_[f + 1]; ++k) {
        const int u = face_indices_[k], v = face_indices_[k + 1 < face_start_[f + 1] ? k + 1 : face_start_[f]];
        face_neighbours_[k] = find_face(edges, edge_key(v, u, nv));
      }
    vertex_face_start_.assign(nv + 1, 0);
    for (int v : face_indices_) ++vertex_face_start_[v + 1];
    for (int v = 0; v < nv; ++v) vertex_face_start_[v + 1] += vertex_face_start_[v];
    vertex_faces_.resize(face_indices_.size());
    std::vector<int> fill(vertex_face_start_.begin(), vertex_face_start_.end() - 1);
    for (int f = 0; f < nf; ++f)
      for (int k = face_start_[f]; k < face_start_[f + 1]; ++k) vertex_faces_[fill[face_indices_[k]]++] = f;
  }
  bounds_ = Aabb{};
  for (const auto& v : vertices_) bounds_.extend(v);
  const double scale = bounds_.diagonal();
  const double tol = kRelTol * scale;
  planes_.resize(nf);
  double area = 0.0;
  for (int f = 0; f < nf; ++f) {
    const Vec3 n2 = newell(vertices_, face(f));
    const double a2 = n2.norm();
    area += 0.5 * a2;
    if (!keep_planes) {
      if (validate && !(a2 > 1e-12 * scale * scale))
        throw GeometryError("face " + std::to_string(f) + " has almost no area (" + fmt(0.5 * a2 / (scale * scale)) +
                            " of the size squared): its vertices are collinear or it is a sliver");
      const Vec3 n = n2 / a2;
      double d = 0.0;
      for (int v : face(f)) d += n.dot(vertices_[v]);
      planes_[f] = {n, d / static_cast<double>(face(f).size())};
    }
    if (validate)
      for (int v : face(f)) {
        const double off = std::abs(planes_[f].signed_distance(vertices_[v]));
        if (off > tol)
          throw GeometryError("face " + std::to_string(f) + " is not planar: vertex " + std::to_string(v) + " is " +
                              fmt(off / scale) + " of the size off its plane");
      }
  }

  // Mass properties by signed tetrahedra from a reference vertex (exact for any closed surface).
  const Vec3 r = vertices_[0];
  double v6 = 0.0;
  Vec3 m1 = Vec3::Zero();
  Mat3 m2 = Mat3::Zero();
  for (int f = 0; f < nf; ++f) {
    auto loop = face(f);
    const Vec3 q0 = vertices_[loop[0]] - r;
    for (size_t k = 1; k + 1 < loop.size(); ++k) {
      const Vec3 q1 = vertices_[loop[k]] - r, q2 = vertices_[loop[k + 1]] - r;
      const double t = q0.dot(q1.cross(q2));  // 6 x signed volume
      const Vec3 s = q0 + q1 + q2;
      v6 += t;
      m1 += t * s;
      // integral of x x^T over the tetrahedron (0, q0, q1, q2) = V/20 (sum q q^T + s s^T)
      m2 += t * (q0 * q0.transpose() + q1 * q1.transpose() + q2 * q2.transpose() + s * s.transpose());
    }
  }
  const double volume = v6 / 6.0;
  if (validate && !(volume > 0.0)) {
    if (volume < 0.0) throw GeometryError("the faces are wound clockwise seen from outside (inward normals)");
    throw GeometryError("the polyhedron has no volume");
  }
  const Vec3 c_rel = m1 / (4.0 * v6);
  Mat3 second = m2 / 120.0 - volume * c_rel * c_rel.transpose();  // about the centroid
  second = 0.5 * (second + second.transpose());
  mass_.volume = volume;
  mass_.centroid = r + c_rel;
  mass_.inertia = second.trace() * Mat3::Identity() - second;
  Eigen::SelfAdjointEigenSolver<Mat3> eig(mass_.inertia);
  mass_.principal_moments = eig.eigenvalues();
  mass_.principal_axes = eig.eigenvectors();
  if (mass_.principal_axes.determinant() < 0) mass_.principal_axes.col(2) *= -1.0;
  mass_.surface_area = area;
  mass_.r_eq = std::cbrt(3.0 * std::max(volume, 0.0) / (4.0 * M_PI));

  if (validate)
    for (int f = 0; f < nf; ++f)
      for (int v = 0; v < static_cast<int>(vertices_.size()); ++v) {
        const double out = planes_[f].signed_distance(vertices_[v]);
        if (out > tol)
          throw GeometryError("not convex: vertex " + std::to_string(v) + " lies " + fmt(out / mass_.r_eq) +
                              " r_eq outside the plane of face " + std::to_string(f));
      }
}

std::vector<std::vector<int>> ConvexPolyhedron::faces() const {
  std::vector<std::vector<int>> out;
  for (int f = 0; f < num_faces(); ++f) out.emplace_back(face(f).begin(), face(f).end());
  return out;
}

double ConvexPolyhedron::face_area(int f) const { return 0.5 * newell(vertices_, face(f)).norm(); }

double ConvexPolyhedron::volume_by_divergence() const {
  // V = surface integral of (x - c_x) n_x dA, per fan triangle: mean x times the x-component of
  // its area vector. Uses the vertices only (no face planes, no tetrahedra).
  const double cx = mass_.centroid.x();
  double v = 0.0;
  for (int f = 0; f < num_faces(); ++f) {
    auto loop = face(f);
    const Vec3& p0 = vertices_[loop[0]];
    for (size_t k = 1; k + 1 < loop.size(); ++k) {
      const Vec3& p1 = vertices_[loop[k]];
      const Vec3& p2 = vertices_[loop[k + 1]];
      const double ax = 0.5 * ((p1.y() - p0.y()) * (p2.z() - p0.z()) - (p1.z() - p0.z()) * (p2.y() - p0.y()));
      v += ((p0.x() + p1.x() + p2.x()) / 3.0 - cx) * ax;
    }
  }
  return v;
}

double ConvexPolyhedron::max_plane_distance(const Vec3& x) const {
  double m = -std::numeric_limits<double>::infinity();
  for (const auto& p : planes_) m = std::max(m, p.signed_distance(x));
  return m;
}

ConvexPolyhedron ConvexPolyhedron::transformed(const Mat3& rotation, const Vec3& translation) const {
  if (!rotation.allFinite() || !translation.allFinite())
    throw GeometryError("transform has a NaN or infinite entry");
  if ((rotation.transpose() * rotation - Mat3::Identity()).norm() > 1e-9 || rotation.determinant() < 0)
    throw GeometryError("transform is not a rotation (R^T R != I or det R < 0)");
  ConvexPolyhedron p = *this;
  for (auto& v : p.vertices_) v = rotation * v + translation;  // topology, and so neighbours, unchanged
  for (auto& pl : p.planes_) {
    pl.n = rotation * pl.n;
    pl.d += pl.n.dot(translation);
  }
  p.finish(false, true);
  return p;
}

ConvexPolyhedron ConvexPolyhedron::scaled(const Vec3& factors) const {
  if (!(factors.array() > 0.0).all() || !factors.allFinite())
    throw GeometryError("scale factors must be positive and finite");
  ConvexPolyhedron p = *this;
  for (auto& v : p.vertices_) v = v.cwiseProduct(factors);
  for (auto& pl : p.planes_) {  // n·x <= d becomes (n / s)·x' <= d
    const Vec3 m = pl.n.cwiseQuotient(factors);
    const double len = m.norm();
    pl.n = m / len;
    pl.d /= len;
  }
  p.finish(false, true);
  return p;
}

ConvexPolyhedron ConvexPolyhedron::in_principal_frame(Mat3* rotation, Vec3* translation) const {
  const Mat3 R = mass_.principal_axes;
  const Vec3 t = mass_.centroid;
  if (rotation) *rotation = R;
  if (translation) *translation = t;
  return transformed(R.transpose(), -(R.transpose() * t));
}

}  // namespace ballast
