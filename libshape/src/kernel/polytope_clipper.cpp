#include "kernel/polytope_clipper.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <functional>

namespace ballast::detail {

void PolytopeClipper::Polytope::grow(int v, int f, int l) {
  auto grow = [](auto& vec, size_t n) {
    if (vec.size() < n) vec.resize(std::max(n, 2 * vec.size()));
  };
  grow(pos, static_cast<size_t>(v));
  grow(face_start, static_cast<size_t>(f) + 1);
  grow(face_label, static_cast<size_t>(f));
  grow(loop_vertex, static_cast<size_t>(l));
  grow(loop_neighbour, static_cast<size_t>(l));
}

void PolytopeClipper::set_box(const Vec3& lo, const Vec3& hi) {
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
  Polytope& P = *cur_;
  P.reserve(8, 6, 24);
  for (int i = 0; i < 8; ++i) P.pos[i] = Vec3(i & 1 ? hi.x() : lo.x(), i & 2 ? hi.y() : lo.y(), i & 4 ? hi.z() : lo.z());
  P.face_start[0] = 0;
  for (int f = 0; f < 6; ++f) {
    for (int k = 0; k < 4; ++k) {
      P.loop_vertex[4 * f + k] = loops[f][k];
      P.loop_neighbour[4 * f + k] = nbrs[f][k];
    }
    P.face_label[f] = -1 - f;
    P.face_start[f + 1] = 4 * (f + 1);
  }
  P.nv = 8;
  P.nf = 6;
  P.nl = 24;
  lo_ = lo;
  hi_ = hi;
}

void PolytopeClipper::set_polyhedron(std::span<const Vec3> vertices, std::span<const int> face_start,
                                     std::span<const int> face_indices, std::span<const int> face_neighbours,
                                     int label_offset, const Aabb& bounds) {
  Polytope& P = *cur_;
  const int nv = static_cast<int>(vertices.size()), nf = static_cast<int>(face_start.size()) - 1,
            nl = static_cast<int>(face_indices.size());
  P.reserve(nv, nf, nl);
  std::copy(vertices.begin(), vertices.end(), P.pos.begin());
  std::copy(face_start.begin(), face_start.end(), P.face_start.begin());
  std::copy(face_indices.begin(), face_indices.end(), P.loop_vertex.begin());
  for (int k = 0; k < nl; ++k) P.loop_neighbour[k] = face_neighbours[k] + label_offset;
  for (int f = 0; f < nf; ++f) P.face_label[f] = f + label_offset;
  P.nv = nv;
  P.nf = nf;
  P.nl = nl;
  lo_ = bounds.lo;
  hi_ = bounds.hi;
}

void PolytopeClipper::update_bounds() {
  const Polytope& P = *cur_;
  BoxAccumulator box(P.pos[0]);
  for (int i = 1; i < P.nv; ++i) box.add(P.pos[i]);
  box.store(lo_, hi_);
}

bool PolytopeClipper::has_label_in(int lo, int hi) const {
  const Polytope& P = *cur_;
  for (int f = 0; f < P.nf; ++f)
    if (P.face_label[f] >= lo && P.face_label[f] <= hi) return true;
  return false;
}

void PolytopeClipper::next_stamp(size_t edges) {
  if (cut_table_.size() < 2 * edges + 2) {
    size_t n = 64;
    while (n < 2 * edges + 2) n *= 2;
    cut_table_.assign(n, CutSlot{});
    cut_mask_ = static_cast<unsigned>(n - 1);
    stamp_ = 0;
  }
  if (++stamp_ == 0) {  // wrapped: clear for real
    for (auto& c : cut_table_) c.stamp = 0;
    stamp_ = 1;
  }
}

// Signed distances and sides (-1 in, 0 on, +1 out) of the first n points; counts of in and out.
void PolytopeClipper::classify(const Vec3* points, int n, const Vec3& normal, double d, double eps, int& n_in,
                               int& n_out) {
  if (dist_.size() < static_cast<size_t>(n)) {
    dist_.resize(n);
    side_.resize(n);
    remap_.resize(n);
  }
  n_in = n_out = 0;
  for (int i = 0; i < n; ++i) {
    const double s = normal.dot(points[i]) - d;
    dist_[i] = s;
    const signed char c = static_cast<signed char>((s > eps) - (s < -eps));
    side_[i] = c;
    n_out += c > 0;
    n_in += c < 0;
  }
}

// Kept vertices (in or on) first, in order, without branches; crossing points will follow them.
void PolytopeClipper::compact_kept(const Vec3* points, int n, Polytope& dst) {
  n_new_ = 0;
  for (int i = 0; i < n; ++i) {
    const int keep = side_[i] <= 0;
    dst.pos[n_new_] = points[i];
    remap_[i] = (n_new_ & -keep) | (keep - 1);  // keep ? n_new_ : -1, without a branch
    n_new_ += keep;
  }
}

// Writes the part of one crossed face (loop lv[begin, end), neighbours nbr(k)) that is inside the
// plane into dst at w, and records its cap-side edge.
template <class Neighbour>
void PolytopeClipper::cut_face(const int* lv, Neighbour nbr, int begin, int end, int face_label, const Vec3* src,
                               Polytope& dst, int& w, int label) {
  int* const ov = dst.loop_vertex.data();
  int* const on = dst.loop_neighbour.data();
  const int face_begin = w;
  int cap_entry = -1, cap_entry2 = -1;  // entries whose edge runs along the cap (a convex face has one)
  for (int k = begin; k < end; ++k) {
    const int a = lv[k], b = lv[k + 1 < end ? k + 1 : begin];
    const int e = nbr(k);
    const signed char sa = side_[a], sb = side_[b];
    if (sa < 0) {
      ov[w] = remap_[a];
      on[w++] = e;
      if (sb > 0) {  // leaving: the edge from the crossing point runs along the new cap
        ov[w] = cut_vertex(a, b, src, dst.pos.data());
        (cap_entry < 0 ? cap_entry : cap_entry2) = w;
        on[w++] = label;
      }
    } else if (sa == 0) {
      if (sb == 0) on_edges_.push_back(w);
      if (sb > 0) (cap_entry < 0 ? cap_entry : cap_entry2) = w;
      ov[w] = remap_[a];
      on[w++] = sb > 0 ? label : e;
    } else if (sb < 0) {  // entering again
      ov[w] = cut_vertex(a, b, src, dst.pos.data());
      on[w++] = e;
    }
  }
  for (int c : {cap_entry, cap_entry2})  // a second one only when rounding bends a face
    if (c >= 0) cap_.push_back({ov[c + 1 < w ? c + 1 : face_begin], ov[c], face_label});
}

// An edge lying on the plane whose neighbouring face was dropped now borders the cap.
template <class Dropped>
void PolytopeClipper::relabel_on_edges(Polytope& dst, int nfo, int label, Dropped dropped) {
  for (int k : on_edges_)
    if (dropped(dst.loop_neighbour[k])) {
      dst.loop_neighbour[k] = label;
      const int f = static_cast<int>(std::upper_bound(dst.face_start.begin(), dst.face_start.begin() + nfo + 1, k) -
                                     dst.face_start.begin()) - 1;
      const int next = k + 1 < dst.face_start[f + 1] ? k + 1 : dst.face_start[f];
      cap_.push_back({dst.loop_vertex[next], dst.loop_vertex[k], dst.face_label[f]});
    }
}

// The point where the plane crosses edge (a, b) of `src`, created once per edge in `dst`. Each crossed
// edge is asked for twice (once from each face); a small hash table finds the twin. Interpolating
// from the lower index makes the point bit-identical whichever face (and whichever side of a cut)
// asks for it.
inline int PolytopeClipper::cut_vertex(int a, int b, const Vec3* src, Vec3* dst) {
  const int lo = std::min(a, b), hi = std::max(a, b);
  unsigned h = (static_cast<unsigned>(lo) * 2654435761u ^ static_cast<unsigned>(hi)) & cut_mask_;
  while (cut_table_[h].stamp == stamp_) {
    if (cut_table_[h].a == lo && cut_table_[h].b == hi) return cut_table_[h].v;
    h = (h + 1) & cut_mask_;
  }
  const double t = dist_[lo] / (dist_[lo] - dist_[hi]);
  const int v = n_new_++;
  dst[v] = src[lo] + t * (src[hi] - src[lo]);
  cut_table_[h] = {lo, hi, v, stamp_};
  return v;
}

bool PolytopeClipper::clip(const Vec3& n, double d, int label, double eps) {
  Polytope& P = *cur_;
  if (P.nf == 0) return false;
  // Most planes miss a small polytope: its bounding box proves it without looking at the vertices.
  if (box_reach(n, d) <= eps) return true;
  const int nv = P.nv, nf = P.nf, nl = P.nl;
  int n_in, n_out;
  classify(P.pos.data(), nv, n, d, eps, n_in, n_out);
  if (n_out == 0) return true;  // entirely inside, or touching: unchanged
  if (n_in == 0) {              // entirely outside, or only a flat remainder on the plane
    make_empty();
    return false;
  }

  // Output sized for the worst case: every face gains at most one entry; the cap, added later, one
  // edge per face.
  Polytope& Q = *nxt_;
  Q.reserve(nv + nl / 2 + 1, nf + 1, nl + 3 * nf + 1);
  compact_kept(P.pos.data(), nv, Q);
  next_stamp(static_cast<size_t>(nl) / 2);
  removed_labels_.clear();
  on_edges_.clear();
  cap_.clear();
  int* const ov = Q.loop_vertex.data();
  int* const on = Q.loop_neighbour.data();
  const int* const lv = P.loop_vertex.data();
  const int* const ln = P.loop_neighbour.data();
  const signed char* const side = side_.data();
  int w = 0, nfo = 0;
  Q.face_start[0] = 0;

  // Per face: count sides first (cheap, no branches); only faces the plane crosses take the slow path.
  // Faces wholly outside are dropped, faces wholly inside copied.
  for (int f = 0; f < nf; ++f) {
    const int begin = P.face_start[f], end = P.face_start[f + 1];
    int in = 0, out = 0;
    for (int k = begin; k < end; ++k) {
      const signed char c = side[lv[k]];
      in += c < 0;
      out += c > 0;
    }
    if (in == 0) {  // outside, or touching the plane at a vertex or an edge
      removed_labels_.push_back(P.face_label[f]);
      continue;
    }
    if (out == 0) {
      for (int k = begin; k < end; ++k) {
        const int a = lv[k];
        if (side[a] == 0 && side[lv[k + 1 < end ? k + 1 : begin]] == 0) on_edges_.push_back(w);
        ov[w] = remap_[a];
        on[w++] = ln[k];
      }
    } else {
      cut_face(lv, [&](int k) { return ln[k]; }, begin, end, P.face_label[f], P.pos.data(), Q, w, label);
    }
    Q.face_label[nfo++] = P.face_label[f];
    Q.face_start[nfo] = w;
  }
  relabel_on_edges(Q, nfo, label, [&](int l) {
    return std::find(removed_labels_.begin(), removed_labels_.end(), l) != removed_labels_.end();
  });
  Q.nv = n_new_;
  Q.nf = nfo;
  Q.nl = w;
  std::swap(cur_, nxt_);
  if (nfo == 0) {
    make_empty();
    return false;
  }
  update_bounds();
  return close_cap(label);
}

void PolytopeClipper::collect_cap_edges(int label) {
  // Without branching on the data (the comparisons are unpredictable): write every candidate,
  // advance only over cap edges.
  const Polytope& P = *cur_;
  if (cap_.size() < static_cast<size_t>(P.nl) + 1) cap_.resize(P.nl + 1);
  size_t n = 0;
  for (int f = 0; f < P.nf; ++f) {
    const int begin = P.face_start[f], end = P.face_start[f + 1];
    for (int k = begin; k < end; ++k) {
      cap_[n] = {P.loop_vertex[k + 1 < end ? k + 1 : begin], P.loop_vertex[k], P.face_label[f]};
      n += P.loop_neighbour[k] == label;
    }
  }
  cap_.resize(n);
}

// cap_ holds the cap-side edges of the surviving faces, reversed: chain them into the cap's loop.
bool PolytopeClipper::close_cap(int label) {
  Polytope& P = *cur_;
  const size_t n = cap_.size();
  if (n < 3) {
    // Nothing with area on the plane: the remainder is degenerate (a sliver thinner than eps).
    make_empty();
    return false;
  }
  if (cap_next_.size() < static_cast<size_t>(P.nv)) cap_next_.resize(P.nv);
  std::fill(cap_next_.begin(), cap_next_.begin() + P.nv, -1);
  for (size_t i = 0; i < n; ++i) cap_next_[cap_[i].from] = static_cast<int>(i);
  P.reserve(P.nv, P.nf + 1, P.nl + static_cast<int>(n));
  const int first = cap_[0].from;
  const int start = P.nl;
  int current = 0;
  size_t added = 0;
  while (added < n) {
    P.loop_vertex[P.nl] = cap_[current].from;
    P.loop_neighbour[P.nl++] = cap_[current].neighbour;
    ++added;
    const int to = cap_[current].to;
    if (to == first) break;
    current = cap_next_[to];
    if (current < 0) break;  // inconsistent rounding: keep what chained
  }
  if (added >= 3) {
    P.face_label[P.nf++] = label;
    P.face_start[P.nf] = P.nl;
  } else {
    P.nl = start;
  }
  return true;
}

void PolytopeClipper::volume_and_centroid(double& volume, Vec3& centroid) const {
  const Polytope& P = *cur_;
  if (P.nf == 0) {
    volume = 0.0;
    centroid.setZero();
    return;
  }
  const Vec3 r = P.pos[P.loop_vertex[0]];
  double v6 = 0.0;
  Vec3 m = Vec3::Zero();
  for (int f = 0; f < P.nf; ++f) {
    const int begin = P.face_start[f], end = P.face_start[f + 1];
    const Vec3 q0 = P.pos[P.loop_vertex[begin]] - r;
    Vec3 qi = P.pos[P.loop_vertex[begin + 1]] - r;
    for (int k = begin + 2; k < end; ++k) {
      const Vec3 qj = P.pos[P.loop_vertex[k]] - r;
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
  const Polytope& P = *cur_;
  vertices.assign(P.pos.begin(), P.pos.begin() + P.nv);
  faces.clear();
  face_labels.assign(P.face_label.begin(), P.face_label.begin() + P.nf);
  for (int f = 0; f < P.nf; ++f)
    faces.emplace_back(P.loop_vertex.begin() + P.face_start[f], P.loop_vertex.begin() + P.face_start[f + 1]);
}

}  // namespace ballast::detail
