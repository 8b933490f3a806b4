#include "kernel/vertex_clipper.h"

#include <algorithm>
#include <limits>

namespace ballast::detail {
namespace {

// The slot of a vertex whose face is on the right of the edge in slot j.
constexpr int kRight[3] = {2, 0, 1};

// Grow-only scratch: at least n elements, with slack.
template <class V>
inline void fit(V& v, size_t n) {
  if (v.size() < n) v.resize(std::max(n, 2 * v.size()));
}

#ifdef __SSE2__
// Folds the two lanes of running minima and maxima into low and high.
inline void fold_min_max(__m128d lo2, __m128d hi2, double& low, double& high) {
  low = std::min(_mm_cvtsd_f64(lo2), _mm_cvtsd_f64(_mm_unpackhi_pd(lo2, lo2)));
  high = std::max(_mm_cvtsd_f64(hi2), _mm_cvtsd_f64(_mm_unpackhi_pd(hi2, hi2)));
}
#endif

// Where vertex v is in the loop face_indices[begin, end) (it is there). Faces of up to 8 vertices
// (nearly all of a rock's) are searched in one 8-wide comparison, without a branch per vertex.
inline int position_in_loop(const int* loop, int nl, int begin, int end, int v) {
#ifdef __SSE2__
  const int len = end - begin;
  if (len <= 8 && nl >= 8) {
    const int from = std::min(begin, nl - 8);  // the window stays inside the array
    const __m128i key = _mm_set1_epi32(v);
    const __m128i w0 = _mm_loadu_si128(reinterpret_cast<const __m128i*>(loop + from));
    const __m128i w1 = _mm_loadu_si128(reinterpret_cast<const __m128i*>(loop + from + 4));
    const unsigned hits = static_cast<unsigned>(_mm_movemask_ps(_mm_castsi128_ps(_mm_cmpeq_epi32(w0, key)))) |
                          static_cast<unsigned>(_mm_movemask_ps(_mm_castsi128_ps(_mm_cmpeq_epi32(w1, key)))) << 4;
    const int shift = begin - from;
    return begin + __builtin_ctz((hits >> shift) & ((1u << len) - 1));
  }
#endif
  int k = begin;
  while (loop[k] != v) ++k;
  return k;
}

}  // namespace

void VertexClipper::Piece::grow(int v) {
  fit(pos, static_cast<size_t>(v));
  fit(node, static_cast<size_t>(v));
  fit(live, static_cast<size_t>(v));
}

void VertexClipper::Piece::set_all(int n) {
  nv = n_live = n;
  for (int v = 0; v < n; ++v) live[v] = v;
}

// Local faces 0..count-1 are the input's, labelled from label_offset; later cuts add theirs.
void VertexClipper::set_faces(int count, int label_offset) {
  const size_t need = static_cast<size_t>(count) + 1;
  if (label_.size() < need)
    for (auto* v : {&label_, &link_left_, &link_right_, &anchor_}) fit(*v, need);
  for (int f = 0; f < count; ++f) label_[f] = f + label_offset;
  nf_ = count;
}

int VertexClipper::new_face(int label) {
  const size_t need = static_cast<size_t>(nf_) + 1;
  if (label_.size() < need)
    for (auto* v : {&label_, &link_left_, &link_right_, &anchor_}) fit(*v, need);
  label_[nf_] = label;
  return nf_++;
}

// Signed distances; only when the plane cuts (some vertex beyond eps, some strictly inside), also the
// kept vertices in order and, per vertex, its index among them or -1 when it is outside. Returns
// the number kept: n when nothing is outside, 0 when nothing is strictly inside (the rest would be
// flat). The distances first: most planes that reach the box cut nothing, and then that is all.
// Without branches per vertex (the sides are unpredictable).
int VertexClipper::classify(const Vec3* points, int n, const Vec3& normal, double d, double eps) {
  const size_t need = static_cast<size_t>(n);
  fit(dist_, need);
  fit(kept_, need);
  fit(remap_, need);
  double* const dist = dist_.data();
  const double nx = normal.x(), ny = normal.y(), nz = normal.z();
  double low = std::numeric_limits<double>::infinity(), high = -low;
  int i = 0;
#ifdef __SSE2__
  // Two vertices at a time: their six coordinates are three pairs, (x0 y0) (z0 x1) (y1 z1), multiplied
  // by (nx ny) (nz nx) (ny nz) and regrouped; the sums are in the scalar code's order, bit for bit.
  {
    const __m128d nxy = _mm_set_pd(ny, nx), nzx = _mm_set_pd(nx, nz), nyz = _mm_set_pd(nz, ny), dd = _mm_set1_pd(d);
    __m128d lo2 = _mm_set1_pd(low), hi2 = _mm_set1_pd(high);
    for (; i + 1 < n; i += 2) {
      const double* const p = points[i].data();  // Vec3 is three packed doubles
      const __m128d a = _mm_mul_pd(_mm_loadu_pd(p), nxy), b = _mm_mul_pd(_mm_loadu_pd(p + 2), nzx),
                    c = _mm_mul_pd(_mm_loadu_pd(p + 4), nyz);
      const __m128d s = _mm_sub_pd(
          _mm_add_pd(_mm_add_pd(_mm_shuffle_pd(a, b, 2), _mm_shuffle_pd(a, c, 1)), _mm_shuffle_pd(b, c, 2)), dd);
      _mm_storeu_pd(dist + i, s);
      lo2 = _mm_min_pd(s, lo2);
      hi2 = _mm_max_pd(s, hi2);
    }
    fold_min_max(lo2, hi2, low, high);
  }
#endif
  for (; i < n; ++i) {
    const double s = nx * points[i].x() + ny * points[i].y() + nz * points[i].z() - d;
    dist[i] = s;
    low = std::min(low, s);
    high = std::max(high, s);
  }
  if (!(high > eps)) return n;
  if (!(low < -eps)) return 0;
  int* const kept = kept_.data();
  int* const remap = remap_.data();
  int nk = 0;
  for (i = 0; i < n; ++i) {
    const int out = dist[i] > eps;
    kept[nk] = i;
    remap[i] = nk | -out;
    nk += 1 - out;
  }
  return nk;
}

// The first cut, copying what it keeps of the input: dst's vertices 0..nk-1 become the kept vertices
// of src (kept_ order) and the ones after them the points where edges leave the plane; sets the
// box. Returns the number of vertices.
int VertexClipper::build_cut(const Vec3* src_pos, const Node* src, int nk, Piece& dst, int cap) {
  dst.reserve(4 * nk + 1);
  fit(leaving_, 3 * static_cast<size_t>(nk) + 1);
  const int* const kept = kept_.data();
  const int* const remap = remap_.data();
  const double* const dist = dist_.data();
  int* const leaving = leaving_.data();
  Node* const node = dst.node.data();
  Vec3* const pos = dst.pos.data();
  BoxAccumulator box(src_pos[kept[0]]);
  int nx = nk;
  for (int r = 0; r < nk; ++r) {
    const int i = kept[r];
    const Node& a = src[i];
    Node& q = node[r];
    pos[r] = src_pos[i];
    box.add(src_pos[i]);
    // Edge j: listed in any case, and the list advanced (a new vertex made) only if it leaves.
    auto edge = [&](int j) __attribute__((always_inline)) {
      const int to = remap[a.n[j]], out = static_cast<int>(static_cast<unsigned>(to) >> 31);
      leaving[nx - nk] = 3 * r + j;
      q.n[j] = to ^ ((to ^ nx) & -out);  // out ? nx : to
      nx += out;
    };
    edge(0);
    edge(1);
    edge(2);
    q.f[0] = a.f[0];
    q.f[1] = a.f[1];
    q.f[2] = a.f[2];
  }
  // The new vertices, interpolated from the kept end, with their faces: on the right of the edge,
  // the cap, on its left. The cap-linking tables are filled on the way.
  int* const left = link_left_.data();
  int* const right = link_right_.data();
  for (int x = nk; x < nx; ++x) {
    const int e = leaving[x - nk], r = e / 3, j = e - 3 * r;
    const int i = kept[r];
    const Node& a = src[i];
    const int o = a.n[j];
    const double si = dist[i];
    pos[x] = src_pos[i] + (si / (si - dist[o])) * (src_pos[o] - src_pos[i]);
    box.add(pos[x]);
    Node& q = node[x];
    q.n[0] = r;
    q.f[0] = a.f[kRight[j]];
    q.f[1] = cap;
    q.f[2] = a.f[j];
    right[q.f[0]] = x;
    left[q.f[2]] = x;
  }
  box.store(lo_, hi_);
  link_cap(dst, nk, nx);
  return nx;
}

// The new vertices [first, end) know their kept neighbour (n[0]) and their faces: f[0] on the right
// of the cut edge, f[2] on its left, f[1] the cap. Their cap neighbours are the other new vertex of
// face f[0] (n[1]) and of face f[2] (n[2]). Around any face, the plane is crossed as often leaving
// the kept side as entering it; in a convex face once each, so a table per face of who left and
// who entered (filled by the caller) finds the partners. Rounding can bend a face so that the plane
// crosses it four times: an entry of the tables then was overwritten, which the check finds, and
// walking the faces links the cap whatever its shape.
void VertexClipper::link_cap(Piece& dst, int first, int end) {
  const int* const left = link_left_.data();
  const int* const right = link_right_.data();
  Node* const node = dst.node.data();
  int bad = 0;
  for (int x = first; x < end; ++x) {
    Node& q = node[x];
    const int r = q.f[0], l = q.f[2];
    q.n[1] = left[r];
    q.n[2] = right[l];
    bad |= (right[r] ^ x) | (left[l] ^ x);
  }
  if (bad) walk_cap(dst, first, end);
}

// From each new vertex x along its face f[0] (counter-clockwise: first to its kept neighbour, then on
// over kept vertices) to the next new vertex z: the cap edge x -> z, which z sees as its n[2].
void VertexClipper::walk_cap(Piece& dst, int first, int end) {
  Node* const node = dst.node.data();
  for (int x = first; x < end; ++x) {
    int prev = x, cur = node[x].n[0];
    for (int steps = 0; cur < first && steps <= first; ++steps) {  // a face has at most `first` kept vertices
      const Node& c = node[cur];
      const int back = (c.n[1] == prev) + 2 * (c.n[2] == prev);
      prev = cur;
      cur = c.n[(back + 2) % 3];
    }
    node[x].n[1] = cur;
    node[cur].n[2] = x;
  }
}

bool VertexClipper::set_clipped_polyhedron(std::span<const Vec3> vertices, std::span<const int> face_start,
                                           std::span<const int> face_indices, std::span<const int> face_neighbours,
                                           std::span<const int> vertex_face_start, std::span<const int> vertex_faces,
                                           int label_offset, const Aabb& bounds, const Vec3& n, double d, int label,
                                           double eps) {
  const int nv = static_cast<int>(vertices.size());
  const int nf = static_cast<int>(face_start.size()) - 1;
  const int nl = static_cast<int>(face_indices.size());
  const int nk = classify(vertices.data(), nv, n, d, eps);
  if (nk == 0) {
    make_empty();
    return false;
  }
  const bool cuts = nk < nv;
  if (!cuts)  // all kept (classify left the lists alone)
    for (int i = 0; i < nv; ++i) kept_[i] = remap_[i] = i;
  set_faces(nf, label_offset);
  if (nl != 3 * nv) {  // some vertex has degree > 3 (every vertex has at least 3)
    set_polyhedron_split(vertices, face_start, face_indices, face_neighbours, vertex_face_start);
    lo_ = bounds.lo;
    hi_ = bounds.hi;
    clip(n, d, label, eps);  // something strictly inside: keeps volume
    return true;
  }

  // The kept vertices as nodes: from each face around the vertex, the edge to the next vertex of its
  // loop, with that face on its left and the face across on its right; counter-clockwise, the edge
  // after edge 0 has edge 0's left face on its right (one comparison, applied without a branch).
  fit(input_, static_cast<size_t>(nv));
  Node* const input = input_.data();
  const int* const kept = kept_.data();
  const int* const loop = face_indices.data();
  const int* const start = face_start.data();
  for (int r = 0; r < nk; ++r) {
    const int a = kept[r];
    const int* const faces = vertex_faces.data() + 3 * a;
    int to[3], right[3];
    auto edge = [&](int i) __attribute__((always_inline)) {
      const int begin = start[faces[i]], end = start[faces[i] + 1];
      const int k = position_in_loop(loop, nl, begin, end, a), next = k + 1;
      to[i] = loop[next - (-(next == end) & (end - begin))];
      right[i] = face_neighbours[k];
    };
    edge(0);
    edge(1);
    edge(2);
    const int swap = right[1] != faces[0];
    input[a] = {{to[0], to[1 + swap], to[2 - swap]}, {faces[0], faces[1 + swap], faces[2 - swap]}};
  }
  piece_.set_all(build_cut(vertices.data(), input, nk, piece_, cuts ? new_face(label) : -1));
  return true;
}

// The whole input as the polytope, a vertex of degree d becoming a chain of d - 2: vertex m of the
// chain has faces m, m+1 and d-1 of the vertex and its edge m+1, the first also edge 0 and the last
// edge d-1, and zero-length edges join neighbours in the chain.
void VertexClipper::set_polyhedron_split(std::span<const Vec3> vertices, std::span<const int> face_start,
                                         std::span<const int> face_indices, std::span<const int> face_neighbours,
                                         std::span<const int> vertex_face_start) {
  const int nv = static_cast<int>(vertices.size());
  const int nf = static_cast<int>(face_start.size()) - 1;
  const size_t nl = face_indices.size();
  fit(count_, static_cast<size_t>(nv));
  fit(first_member_, static_cast<size_t>(nv));
  fit(edge_to_, nl);
  fit(edge_left_, nl);
  fit(edge_right_, nl);
  std::copy(vertex_face_start.begin(), vertex_face_start.end() - 1, count_.begin());
  for (int f = 0; f < nf; ++f)
    for (int k = face_start[f]; k < face_start[f + 1]; ++k) {
      const int slot = count_[face_indices[k]]++;
      edge_to_[slot] = face_indices[k + 1 < face_start[f + 1] ? k + 1 : face_start[f]];
      edge_left_[slot] = f;
      edge_right_[slot] = face_neighbours[k];
    }
  int members = 0;
  for (int a = 0; a < nv; ++a) {
    const int b = vertex_face_start[a], deg = vertex_face_start[a + 1] - b;
    first_member_[a] = members;
    members += deg - 2;
    for (int i = 1; i < deg; ++i) {  // counter-clockwise: the next edge has this one's left face on its right
      int k = i;
      while (k + 1 < deg && edge_right_[b + k] != edge_left_[b + i - 1]) ++k;
      std::swap(edge_to_[b + i], edge_to_[b + k]);
      std::swap(edge_left_[b + i], edge_left_[b + k]);
      std::swap(edge_right_[b + i], edge_right_[b + k]);
    }
  }
  // The vertex of t's chain that holds the edge to `from`.
  auto member_at = [&](int t, int from) {
    const int b = vertex_face_start[t], deg = vertex_face_start[t + 1] - b;
    int i = 0;
    while (edge_to_[b + i] != from) ++i;
    return first_member_[t] + std::clamp(i - 1, 0, deg - 3);
  };
  Piece& P = piece_;
  P.reserve(members);
  for (int a = 0; a < nv; ++a) {
    const int b = vertex_face_start[a], deg = vertex_face_start[a + 1] - b, m0 = first_member_[a];
    const int* const left = edge_left_.data() + b;
    for (int m = 0; m <= deg - 3; ++m) {
      Node& q = P.node[m0 + m];
      P.pos[m0 + m] = vertices[a];
      q.f[0] = left[m];
      q.f[1] = left[m + 1];
      q.f[2] = left[deg - 1];
      q.n[0] = m == 0 ? member_at(edge_to_[b], a) : m0 + m - 1;
      q.n[1] = member_at(edge_to_[b + m + 1], a);
      q.n[2] = m == deg - 3 ? member_at(edge_to_[b + deg - 1], a) : m0 + m + 1;
    }
  }
  P.set_all(members);
}

// In place: the vertices kept keep their indices, those outside leave the live list (their storage
// is not reused until the next polyhedron), and the new vertices are appended. Only the edges of the
// vertices outside are visited, and nothing is copied.
bool VertexClipper::clip(const Vec3& n, double d, int label, double eps) {
  Piece& P = piece_;
  if (P.n_live == 0) return false;
  // Most planes miss a small polytope: its bounding box proves it without looking at the vertices.
  if (box_reach(n, d) <= eps) return true;
  const int nl = P.n_live;
  fit(dist_, static_cast<size_t>(P.nv));
  fit(remap_, static_cast<size_t>(P.nv));
  fit(kept_, static_cast<size_t>(nl));
  double* const dist = dist_.data();
  int* const live = P.live.data();  // (until reserve below)
  const Vec3* const pos = P.pos.data();
  const double nx = n.x(), ny = n.y(), nz = n.z();
  double low = std::numeric_limits<double>::infinity(), high = -low;
  int k = 0;
#ifdef __SSE2__
  // Two vertices at a time, the sums in the scalar code's order, bit for bit.
  {
    const __m128d nxy = _mm_set_pd(ny, nx), nzz = _mm_set1_pd(nz), dd = _mm_set1_pd(d);
    __m128d lo2 = _mm_set1_pd(low), hi2 = _mm_set1_pd(high);
    for (; k + 1 < nl; k += 2) {
      const int v0 = live[k], v1 = live[k + 1];
      const __m128d a = _mm_mul_pd(_mm_loadu_pd(pos[v0].data()), nxy), b = _mm_mul_pd(_mm_loadu_pd(pos[v1].data()), nxy);
      const __m128d z = _mm_mul_pd(_mm_loadh_pd(_mm_load_sd(pos[v0].data() + 2), pos[v1].data() + 2), nzz);
      const __m128d s = _mm_sub_pd(_mm_add_pd(_mm_add_pd(_mm_unpacklo_pd(a, b), _mm_unpackhi_pd(a, b)), z), dd);
      _mm_storel_pd(dist + v0, s);
      _mm_storeh_pd(dist + v1, s);
      lo2 = _mm_min_pd(s, lo2);
      hi2 = _mm_max_pd(s, hi2);
    }
    fold_min_max(lo2, hi2, low, high);
  }
#endif
  for (; k < nl; ++k) {
    const int v = live[k];
    const double s = nx * pos[v].x() + ny * pos[v].y() + nz * pos[v].z() - d;
    dist[v] = s;
    low = std::min(low, s);
    high = std::max(high, s);
  }
  if (!(high > eps)) return true;  // entirely inside, or touching: unchanged
  if (!(low < -eps)) {             // entirely outside, or only a flat remainder on the plane
    make_empty();
    return false;
  }
  // The vertices outside listed (in kept_) and marked (remap_ -1), the others left in the live list.
  int* const outside = kept_.data();
  int* const mark = remap_.data();
  int nk = 0, no = 0;
  for (k = 0; k < nl; ++k) {
    const int v = live[k], out = dist[v] > eps;
    mark[v] = -out;
    outside[no] = v;
    no += out;
    live[nk] = v;
    nk += 1 - out;
  }
  // Each edge from a vertex outside to a kept one gets a new vertex, written in any case and kept
  // (nx advanced) only if the edge leaves the kept side; the kept end's edge is turned to it.
  const int first = P.nv, cap = new_face(label);
  P.reserve(first + 3 * no + 1);
  Node* const node = P.node.data();
  int* const grown = P.live.data() + nk - first;
  int x = first;
  for (int m = 0; m < no; ++m) {
    const int o = outside[m];
    auto edge = [&](int t) __attribute__((always_inline)) {
      const int keep = mark[t] + 1;
      Node& a = node[t];
      const int j = (a.n[1] == o) + 2 * (a.n[2] == o);
      Node& q = node[x];
      q.n[0] = t;
      q.n[1] = o;  // the outside end, until the cap is linked
      q.f[0] = a.f[kRight[j]];
      q.f[2] = a.f[j];
      a.n[j] = o ^ ((o ^ x) & -keep);  // keep ? x : o
      grown[x] = x;
      x += keep;
    };
    const Node& b = node[o];
    const int t0 = b.n[0], t1 = b.n[1], t2 = b.n[2];
    edge(t0);
    edge(t1);
    edge(t2);
  }
  // The new vertices, interpolated from the kept end; the cap-linking tables filled on the way.
  Vec3* const p = P.pos.data();
  int* const left = link_left_.data();
  int* const right = link_right_.data();
  for (int y = first; y < x; ++y) {
    Node& q = node[y];
    const int t = q.n[0], o = q.n[1];
    const double st = dist[t];
    p[y] = p[t] + (st / (st - dist[o])) * (p[o] - p[t]);
    q.f[1] = cap;
    right[q.f[0]] = y;
    left[q.f[2]] = y;
  }
  link_cap(P, first, x);
  P.nv = x;
  P.n_live = nk + x - first;
  const int* const now_live = P.live.data();
  BoxAccumulator box(p[now_live[0]]);
  for (k = 1; k < P.n_live; ++k) box.add(p[now_live[k]]);
  box.store(lo_, hi_);
  return true;
}

void VertexClipper::volume_and_centroid(double& volume, Vec3& centroid) {
  const Piece& P = piece_;
  if (P.n_live == 0) {
    volume = 0.0;
    centroid.setZero();
    return;
  }
  // Each face is fanned from one of its vertices (the last seen): per edge, the tetrahedron from a
  // reference point to that vertex and the edge. Edges touching the anchor add nothing; summing over
  // all edges needs no walk around the faces.
  int* const anchor = anchor_.data();
  const Node* const node = P.node.data();
  const int* const live = P.live.data();
  fit(relative_, static_cast<size_t>(P.nv));
  Vec3* const q = relative_.data();
  const Vec3 r = P.pos[live[0]];
  for (int k = 0; k < P.n_live; ++k) {
    const int v = live[k];
    anchor[node[v].f[0]] = v;
    anchor[node[v].f[1]] = v;
    anchor[node[v].f[2]] = v;
    q[v] = P.pos[v] - r;
  }
  double v6 = 0.0, mx = 0.0, my = 0.0, mz = 0.0;
  for (int k = 0; k < P.n_live; ++k) {
    const int v = live[k];
    const double ax = q[v].x(), ay = q[v].y(), az = q[v].z();
    auto edge = [&](int j) __attribute__((always_inline)) {
      const Vec3& b = q[node[v].n[j]];
      const Vec3& c = q[anchor[node[v].f[j]]];
      const double t = c.x() * (ay * b.z() - az * b.y()) + c.y() * (az * b.x() - ax * b.z()) +
                       c.z() * (ax * b.y() - ay * b.x());
      v6 += t;
      mx += t * (ax + b.x() + c.x());
      my += t * (ay + b.y() + c.y());
      mz += t * (az + b.z() + c.z());
    };
    edge(0);
    edge(1);
    edge(2);
  }
  const Vec3 m(mx, my, mz);
  volume = v6 / 6.0;
  centroid = v6 != 0.0 ? Vec3(r + m / (4.0 * v6)) : r;
}

void VertexClipper::crossings(int na, std::vector<CrossingSegment>& out) {
  const Piece& P = piece_;
  fit(crossing_, 3 * static_cast<size_t>(P.n_live) + 1);
  int* const list = crossing_.data();
  const int* const label = label_.data();
  const int* const live = P.live.data();
  const Node* const node = P.node.data();
  int n = 0;
  for (int k = 0; k < P.n_live; ++k) {
    const int v = live[k];
    const Node& q = node[v];
    const int l0 = label[q.f[0]] < na, l1 = label[q.f[1]] < na, l2 = label[q.f[2]] < na;
    // Edge j has face f[j] on its left and f[j-1] on its right; listed always, kept when it crosses.
    list[n] = 3 * v;
    n += l0 & !l2;
    list[n] = 3 * v + 1;
    n += l1 & !l0;
    list[n] = 3 * v + 2;
    n += l2 & !l1;
  }
  out.clear();
  out.reserve(static_cast<size_t>(n));
  for (int i = 0; i < n; ++i) {
    const int v = list[i] / 3, j = list[i] % 3;
    out.push_back({P.pos[v], P.pos[node[v].n[j]]});
  }
}

}  // namespace ballast::detail
