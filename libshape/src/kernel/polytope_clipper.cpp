#include "kernel/polytope_clipper.h"

#include <algorithm>
#include <array>
#include <cmath>

namespace ballast::detail {

void PolytopeClipper::set_box(const Vec3& lo, const Vec3& hi) {
  pos_.clear();
  for (int i = 0; i < 8; ++i) pos_.emplace_back(i & 1 ? hi.x() : lo.x(), i & 2 ? hi.y() : lo.y(), i & 4 ? hi.z() : lo.z());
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

void PolytopeClipper::set_polyhedron(const ConvexPolyhedron& p) {
  pos_ = p.vertices();
  face_start_.assign(1, 0);
  face_label_.clear();
  loop_vertex_.clear();
  loop_neighbour_.clear();
  // Neighbour labels from the directed-edge table: the face holding v->u is across u->v.
  const int nv = p.num_vertices();
  std::vector<std::pair<long long, int>> edge_face;
  edge_face.reserve(p.face_indices().size());
  for (int f = 0; f < p.num_faces(); ++f) {
    auto loop = p.face(f);
    for (size_t k = 0; k < loop.size(); ++k)
      edge_face.emplace_back(static_cast<long long>(loop[k]) * nv + loop[(k + 1) % loop.size()], f);
  }
  std::sort(edge_face.begin(), edge_face.end());
  auto face_of = [&](int u, int v) {
    const long long key = static_cast<long long>(u) * nv + v;
    auto it = std::lower_bound(edge_face.begin(), edge_face.end(), std::make_pair(key, INT_MIN));
    return (it != edge_face.end() && it->first == key) ? it->second : kUnknownLabel;
  };
  for (int f = 0; f < p.num_faces(); ++f) {
    auto loop = p.face(f);
    for (size_t k = 0; k < loop.size(); ++k) {
      const int u = loop[k], v = loop[(k + 1) % loop.size()];
      loop_vertex_.push_back(u);
      loop_neighbour_.push_back(face_of(v, u));
    }
    face_label_.push_back(f);
    face_start_.push_back(static_cast<int>(loop_vertex_.size()));
  }
}

bool PolytopeClipper::has_label_in(int lo, int hi) const {
  return std::any_of(face_label_.begin(), face_label_.end(), [&](int l) { return l >= lo && l <= hi; });
}

int PolytopeClipper::keep_vertex(int v) {
  if (remap_[v] < 0) {
    remap_[v] = static_cast<int>(npos_.size());
    npos_.push_back(pos_[v]);
  }
  return remap_[v];
}

// The point where the plane crosses edge (a, b). Interpolating from the lower index makes the point
// bit-identical whichever face (and whichever side of a cut) asks for it.
int PolytopeClipper::cut_vertex(int a, int b) {
  const int lo = std::min(a, b), hi = std::max(a, b);
  for (const EdgeCut& e : edge_cuts_)
    if (e.a == lo && e.b == hi) return e.v;
  const double t = dist_[lo] / (dist_[lo] - dist_[hi]);
  const int v = static_cast<int>(npos_.size());
  npos_.push_back(pos_[lo] + t * (pos_[hi] - pos_[lo]));
  edge_cuts_.push_back({lo, hi, v});
  return v;
}

bool PolytopeClipper::clip(const Vec3& n, double d, int label, double eps) {
  const int nv = static_cast<int>(pos_.size());
  if (face_label_.empty()) return false;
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

  npos_.clear();
  nface_start_.assign(1, 0);
  nface_label_.clear();
  nloop_vertex_.clear();
  nloop_neighbour_.clear();
  edge_cuts_.clear();
  removed_labels_.clear();
  remap_.assign(nv, -1);

  const int nf = num_faces();
  for (int f = 0; f < nf; ++f) {
    const int begin = face_start_[f], end = face_start_[f + 1];
    const size_t out_begin = nloop_vertex_.size();
    for (int k = begin; k < end; ++k) {
      const int a = loop_vertex_[k], b = loop_vertex_[k + 1 < end ? k + 1 : begin];
      const int e = loop_neighbour_[k];
      const signed char sa = side_[a], sb = side_[b];
      if (sa < 0) {
        nloop_vertex_.push_back(keep_vertex(a));
        nloop_neighbour_.push_back(e);
        if (sb > 0) {  // leaving: the edge from the crossing point runs along the new cap
          nloop_vertex_.push_back(cut_vertex(a, b));
          nloop_neighbour_.push_back(label);
        }
      } else if (sa == 0) {
        nloop_vertex_.push_back(keep_vertex(a));
        nloop_neighbour_.push_back(sb > 0 ? label : e);
      } else if (sb < 0) {  // entering again
        nloop_vertex_.push_back(cut_vertex(a, b));
        nloop_neighbour_.push_back(e);
      }
    }
    if (nloop_vertex_.size() - out_begin < 3) {  // face cut away (or reduced to an edge on the plane)
      nloop_vertex_.resize(out_begin);
      nloop_neighbour_.resize(out_begin);
      removed_labels_.push_back(face_label_[f]);
    } else {
      nface_label_.push_back(face_label_[f]);
      nface_start_.push_back(static_cast<int>(nloop_vertex_.size()));
    }
  }
  // An edge lying on the plane whose neighbouring face was cut away now borders the cap.
  if (!removed_labels_.empty())
    for (int& e : nloop_neighbour_)
      if (std::find(removed_labels_.begin(), removed_labels_.end(), e) != removed_labels_.end()) e = label;

  std::swap(pos_, npos_);
  std::swap(face_start_, nface_start_);
  std::swap(face_label_, nface_label_);
  std::swap(loop_vertex_, nloop_vertex_);
  std::swap(loop_neighbour_, nloop_neighbour_);
  if (face_label_.empty()) return false;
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
