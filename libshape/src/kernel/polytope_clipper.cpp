#include "kernel/polytope_clipper.h"

#include <algorithm>
#include <array>
#include <cmath>

namespace ballast::detail {

void PolytopeClipper::set_box(const Vec3& lo, const Vec3& hi) {
  pos_.clear();
  for (int i = 0; i < 8; ++i) pos_.emplace_back(i & 1 ? hi.x() : lo.x(), i & 2 ? hi.y() : lo.y(), i & 4 ? hi.z() : lo.z());
  lo_ = lo;
  hi_ = hi;
  // Counter-clockwise loops seen from outside, with the label of the neighbouring face per edge.
  static const int loops[6][4] = {{0, 4, 6, 2}, {1, 3, 7, 5}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 2, 3, 1}, {4, 5, 7, 6}};
  // The face across edge u->v is the one whose loop runs v->u.
  static const auto nbrs = [] {
    std::array<std::array<int, 4>, 6> n{};
    for (int f = 0; f < 6; ++f)
      for (int k = 0; k < 4; ++k)
        for (int g = 0; g < 6; ++g)
          for (int j = 0; j < 4; ++j)
            if (loops[g][j] == loops[f][(k + 1) % 4] && loops[g][(j + 1) % 4] == loops[f][k]) n[f][k] = -1 - g;
    return n;
  }();
  face_start_.assign(1, 0);
  face_label_.clear();
  loop_vertex_.clear();
  loop_neighbour_.clear();
  for (int f = 0; f < 6; ++f) {
    for (int k = 0; k < 4; ++k) {
      loop_vertex_.push_back(loops[f][k]);
      loop_neighbour_.push_back(nbrs[f][k]);
    }
    face_label_.push_back(-1 - f);
    face_start_.push_back(static_cast<int>(loop_vertex_.size()));
  }
}

void PolytopeClipper::set_polyhedron(std::span<const Vec3> vertices, std::span<const int> face_start,
                                     std::span<const int> face_indices, std::span<const int> face_neighbours,
                                     int label_offset, const Aabb& bounds) {
  pos_.assign(vertices.begin(), vertices.end());
  lo_ = bounds.lo;
  hi_ = bounds.hi;
  face_start_.assign(face_start.begin(), face_start.end());
  loop_vertex_.assign(face_indices.begin(), face_indices.end());
  loop_neighbour_.resize(face_neighbours.size());
  for (size_t k = 0; k < face_neighbours.size(); ++k) loop_neighbour_[k] = face_neighbours[k] + label_offset;
  const int nf = static_cast<int>(face_start.size()) - 1;
  face_label_.resize(nf);
  for (int f = 0; f < nf; ++f) face_label_[f] = f + label_offset;
}

void PolytopeClipper::update_bounds() {
  double x0 = pos_[0].x(), x1 = x0, y0 = pos_[0].y(), y1 = y0, z0 = pos_[0].z(), z1 = z0;
  for (const Vec3& p : pos_) {
    x0 = std::min(x0, p.x()); x1 = std::max(x1, p.x());
    y0 = std::min(y0, p.y()); y1 = std::max(y1, p.y());
    z0 = std::min(z0, p.z()); z1 = std::max(z1, p.z());
  }
  lo_ = Vec3(x0, y0, z0);
  hi_ = Vec3(x1, y1, z1);
}

bool PolytopeClipper::has_label_in(int lo, int hi) const {
  return std::any_of(face_label_.begin(), face_label_.end(), [&](int l) { return l >= lo && l <= hi; });
}

// The point where the plane crosses edge (a, b), created once per edge. Interpolating from the lower
// index makes the point bit-identical whichever face (and whichever side of a cut) asks for it.
inline int PolytopeClipper::cut_vertex(int a, int b) {
  const int lo = std::min(a, b), hi = std::max(a, b);
  for (const EdgeCut& e : edge_cuts_)
    if (e.a == lo && e.b == hi) return e.v;
  const double t = dist_[lo] / (dist_[lo] - dist_[hi]);
  const int v = n_new_++;
  npos_[v] = pos_[lo] + t * (pos_[hi] - pos_[lo]);
  edge_cuts_.push_back({lo, hi, v});
  return v;
}

bool PolytopeClipper::set_clipped_polyhedron(std::span<const Vec3> vertices, std::span<const int> face_start,
                                             std::span<const int> face_indices, std::span<const int> face_neighbours,
                                             std::span<const int> vertex_face_start, std::span<const int> vertex_faces,
                                             int label_offset, const Aabb& bounds, const Vec3& n, double d, int label,
                                             double eps) {
  const int nv = static_cast<int>(vertices.size());
  const int nf = static_cast<int>(face_start.size()) - 1;
  dist_.resize(nv);
  side_.resize(nv);
  int n_out = 0, n_in = 0;
  for (int i = 0; i < nv; ++i) {
    const double s = n.dot(vertices[i]) - d;
    dist_[i] = s;
    const signed char c = s > eps ? 1 : (s < -eps ? -1 : 0);
    side_[i] = c;
    n_out += c > 0;
    n_in += c < 0;
  }
  if (n_out == 0 || n_in == 0) {  // nothing cut (or nothing kept): the general path says which
    set_polyhedron(vertices, face_start, face_indices, face_neighbours, label_offset, bounds);
    return n_in == 0 ? clip(n, d, label, eps) : true;
  }
  // The faces that keep something are exactly those around a vertex strictly inside.
  face_mark_.assign(nf, 0);
  marked_faces_.clear();
  for (int v = 0; v < nv; ++v)
    if (side_[v] < 0)
      for (int k = vertex_face_start[v]; k < vertex_face_start[v + 1]; ++k)
        if (!face_mark_[vertex_faces[k]]) {
          face_mark_[vertex_faces[k]] = 1;
          marked_faces_.push_back(vertex_faces[k]);
        }
  std::sort(marked_faces_.begin(), marked_faces_.end());  // keep the faces' order: results do not depend on it, but stay reproducible
  // pos_ temporarily holds the source vertices' positions only where cut_vertex reads them.
  remap_.assign(nv, -1);
  npos_.clear();
  edge_cuts_.clear();
  on_edges_.clear();
  nloop_vertex_.clear();
  nloop_neighbour_.clear();
  nface_start_.assign(1, 0);
  nface_label_.clear();
  auto keep = [&](int v) {
    if (remap_[v] < 0) {
      remap_[v] = static_cast<int>(npos_.size());
      npos_.push_back(vertices[v]);
    }
    return remap_[v];
  };
  auto cut = [&](int a, int b) {
    const int lo = std::min(a, b), hi = std::max(a, b);
    for (const EdgeCut& e : edge_cuts_)
      if (e.a == lo && e.b == hi) return e.v;
    const double t = dist_[lo] / (dist_[lo] - dist_[hi]);
    const int v = static_cast<int>(npos_.size());
    npos_.push_back(vertices[lo] + t * (vertices[hi] - vertices[lo]));
    edge_cuts_.push_back({lo, hi, v});
    return v;
  };
  for (int f : marked_faces_) {
    const int begin = face_start[f], end = face_start[f + 1];
    for (int k = begin; k < end; ++k) {
      const int a = face_indices[k], b = face_indices[k + 1 < end ? k + 1 : begin];
      const int e = face_neighbours[k] + label_offset;
      const signed char sa = side_[a], sb = side_[b];
      if (sa < 0) {
        nloop_vertex_.push_back(keep(a));
        nloop_neighbour_.push_back(e);
        if (sb > 0) {
          nloop_vertex_.push_back(cut(a, b));
          nloop_neighbour_.push_back(label);
        }
      } else if (sa == 0) {
        if (sb == 0) on_edges_.push_back(static_cast<int>(nloop_vertex_.size()));
        nloop_vertex_.push_back(keep(a));
        nloop_neighbour_.push_back(sb > 0 ? label : e);
      } else if (sb < 0) {
        nloop_vertex_.push_back(cut(a, b));
        nloop_neighbour_.push_back(e);
      }
    }
    nface_label_.push_back(f + label_offset);
    nface_start_.push_back(static_cast<int>(nloop_vertex_.size()));
  }
  for (int k : on_edges_) {
    const int g = nloop_neighbour_[k] - label_offset;
    if (g >= 0 && g < nf && !face_mark_[g]) nloop_neighbour_[k] = label;
  }
  std::swap(pos_, npos_);
  std::swap(face_start_, nface_start_);
  std::swap(face_label_, nface_label_);
  std::swap(loop_vertex_, nloop_vertex_);
  std::swap(loop_neighbour_, nloop_neighbour_);
  update_bounds();
  return close_cap(label);
}

bool PolytopeClipper::clip(const Vec3& n, double d, int label, double eps) {
  const int nv = static_cast<int>(pos_.size());
  if (face_label_.empty()) return false;
  // Most planes miss a small polytope: its bounding box proves it without looking at the vertices.
  const double reach = (n.x() > 0 ? n.x() * hi_.x() : n.x() * lo_.x()) + (n.y() > 0 ? n.y() * hi_.y() : n.y() * lo_.y()) +
                       (n.z() > 0 ? n.z() * hi_.z() : n.z() * lo_.z());
  if (reach - d <= eps) return true;
  dist_.resize(nv);
  side_.resize(nv);
  int n_out = 0, n_in = 0;
  for (int i = 0; i < nv; ++i) {
    const double s = n.dot(pos_[i]) - d;
    dist_[i] = s;
    const signed char c = s > eps ? 1 : (s < -eps ? -1 : 0);
    side_[i] = c;
    n_out += c > 0;
    n_in += c < 0;
  }
  if (n_out == 0) return true;  // entirely inside, or touching: unchanged
  if (n_in == 0) {              // entirely outside, or only a flat remainder on the plane
    face_start_.assign(1, 0);
    face_label_.clear();
    loop_vertex_.clear();
    loop_neighbour_.clear();
    pos_.clear();
    return false;
  }

  // Kept vertices first (one pass), crossing points after them; output sized for the worst case
  // (every face gains at most one entry, the cap has at most one edge per face).
  const int nf = num_faces();
  const int nloop = static_cast<int>(loop_vertex_.size());
  npos_.resize(nv + nloop / 2 + 1);
  remap_.resize(nv);
  n_new_ = 0;
  for (int i = 0; i < nv; ++i) {
    remap_[i] = side_[i] <= 0 ? n_new_ : -1;
    if (side_[i] <= 0) npos_[n_new_++] = pos_[i];
  }
  nface_start_.resize(nf + 2);
  nface_label_.resize(nf + 1);
  nloop_vertex_.resize(nloop + 2 * nf + 1);
  nloop_neighbour_.resize(nloop + 2 * nf + 1);
  edge_cuts_.clear();
  removed_labels_.clear();
  on_edges_.clear();
  int* const ov = nloop_vertex_.data();
  int* const on = nloop_neighbour_.data();
  int w = 0, nfo = 0;
  nface_start_[0] = 0;

  // Per face: count sides first (cheap, no branches); only faces the plane crosses take the slow path.
  // Faces wholly outside are dropped, faces wholly inside copied.
  for (int f = 0; f < nf; ++f) {
    const int begin = face_start_[f], end = face_start_[f + 1];
    int in = 0, out = 0;
    for (int k = begin; k < end; ++k) {
      const signed char c = side_[loop_vertex_[k]];
      in += c < 0;
      out += c > 0;
    }
    if (in == 0) {  // outside, or touching the plane at a vertex or an edge
      removed_labels_.push_back(face_label_[f]);
      continue;
    }
    if (out == 0) {
      for (int k = begin; k < end; ++k) {
        const int a = loop_vertex_[k];
        if (side_[a] == 0 && side_[loop_vertex_[k + 1 < end ? k + 1 : begin]] == 0) on_edges_.push_back(w);
        ov[w] = remap_[a];
        on[w++] = loop_neighbour_[k];
      }
    } else {
      for (int k = begin; k < end; ++k) {
        const int a = loop_vertex_[k], b = loop_vertex_[k + 1 < end ? k + 1 : begin];
        const int e = loop_neighbour_[k];
        const signed char sa = side_[a], sb = side_[b];
        if (sa < 0) {
          ov[w] = remap_[a];
          on[w++] = e;
          if (sb > 0) {  // leaving: the edge from the crossing point runs along the new cap
            ov[w] = cut_vertex(a, b);
            on[w++] = label;
          }
        } else if (sa == 0) {
          if (sb == 0) on_edges_.push_back(w);
          ov[w] = remap_[a];
          on[w++] = sb > 0 ? label : e;
        } else if (sb < 0) {  // entering again
          ov[w] = cut_vertex(a, b);
          on[w++] = e;
        }
      }
    }
    nface_label_[nfo++] = face_label_[f];
    nface_start_[nfo] = w;
  }
  // Only an edge lying on the plane can have lost its neighbour (a face touching the plane along
  // it from outside); that edge now borders the cap.
  for (int k : on_edges_)
    if (std::find(removed_labels_.begin(), removed_labels_.end(), on[k]) != removed_labels_.end()) on[k] = label;

  npos_.resize(n_new_);
  nface_start_.resize(nfo + 1);
  nface_label_.resize(nfo);
  nloop_vertex_.resize(w);
  nloop_neighbour_.resize(w);
  std::swap(pos_, npos_);
  std::swap(face_start_, nface_start_);
  std::swap(face_label_, nface_label_);
  std::swap(loop_vertex_, nloop_vertex_);
  std::swap(loop_neighbour_, nloop_neighbour_);
  if (face_label_.empty()) return false;
  update_bounds();
  return close_cap(label);
}

// The cap is bounded by the reversed cap-side edges of the surviving faces; chain them into a loop.
bool PolytopeClipper::close_cap(int label) {
  cap_.clear();
  const int nf = num_faces();
  for (int f = 0; f < nf; ++f) {
    const int begin = face_start_[f], end = face_start_[f + 1];
    for (int k = begin; k < end; ++k)
      if (loop_neighbour_[k] == label)
        cap_.push_back({loop_vertex_[k + 1 < end ? k + 1 : begin], loop_vertex_[k], face_label_[f]});
  }
  if (cap_.size() < 3) {
    // Nothing with area on the plane: the remainder is degenerate (a sliver thinner than eps).
    face_start_.assign(1, 0);
    face_label_.clear();
    loop_vertex_.clear();
    loop_neighbour_.clear();
    pos_.clear();
    return false;
  }
  const size_t n = cap_.size();
  size_t used = 1;
  nloop_vertex_.clear();
  nloop_neighbour_.clear();
  int current = 0;
  const int first = cap_[0].from;
  while (true) {
    nloop_vertex_.push_back(cap_[current].from);
    nloop_neighbour_.push_back(cap_[current].neighbour);
    const int to = cap_[current].to;
    if (to == first) break;
    int next = -1;
    for (size_t i = 1; i < n; ++i)
      if (cap_[i].from == to) { next = static_cast<int>(i); break; }
    if (next < 0 || used >= n) break;  // inconsistent rounding: keep what chained
    current = next;
    ++used;
  }
  if (nloop_vertex_.size() >= 3) {
    loop_vertex_.insert(loop_vertex_.end(), nloop_vertex_.begin(), nloop_vertex_.end());
    loop_neighbour_.insert(loop_neighbour_.end(), nloop_neighbour_.begin(), nloop_neighbour_.end());
    face_label_.push_back(label);
    face_start_.push_back(static_cast<int>(loop_vertex_.size()));
  }
  return true;
}

void PolytopeClipper::volume_and_centroid(double& volume, Vec3& centroid) const {
  if (face_label_.empty()) {
    volume = 0.0;
    centroid.setZero();
    return;
  }
  const Vec3 r = pos_[loop_vertex_[0]];
  double v6 = 0.0;
  Vec3 m = Vec3::Zero();
  const int nf = num_faces();
  for (int f = 0; f < nf; ++f) {
    const int begin = face_start_[f], end = face_start_[f + 1];
    const Vec3 q0 = pos_[loop_vertex_[begin]] - r;
    Vec3 qi = pos_[loop_vertex_[begin + 1]] - r;
    for (int k = begin + 2; k < end; ++k) {
      const Vec3 qj = pos_[loop_vertex_[k]] - r;
      const double t = q0.dot(qi.cross(qj));
      v6 += t;
      m += t * (q0 + qi + qj);
      qi = qj;
    }
  }
  volume = v6 / 6.0;
  centroid = v6 != 0.0 ? Vec3(r + m / (4.0 * v6)) : r;
}

void PolytopeClipper::extract(std::vector<Vec3>& vertices, std::vector<std::vector<int>>& faces,
                              std::vector<int>& face_labels) const {
  vertices = pos_;
  faces.clear();
  face_labels = face_label_;
  for (int f = 0; f < num_faces(); ++f)
    faces.emplace_back(loop_vertex_.begin() + face_start_[f], loop_vertex_.begin() + face_start_[f + 1]);
}

}  // namespace ballast::detail
