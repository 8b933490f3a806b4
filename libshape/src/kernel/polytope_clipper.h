// PolytopeClipper: a small convex polytope that is cut by planes in place. The engine behind
// half-space intersection and cutting a rock in two (the overlap of two rocks has its own,
// VertexClipper: vertex_clipper.h).
//
// The polytope is a set of faces, each a loop of vertex indices (counter-clockwise seen from outside)
// carrying a label (which plane made it) and, per edge, the label of the face across that edge. Labels
// let the caller find which input plane each face came from and which edges separate a face of one
// body from a face of the other (the surface-crossing segments of the contact law).
// Vertices within `eps` of a cutting plane count as lying on it, so coplanar faces, shared vertices
// and touching bodies produce no slivers. Two buffer sets are swapped between clips and only ever
// grow: after warm-up a clip allocates nothing and initialises nothing it does not write.
#pragma once
#include <algorithm>
#include <climits>
#include <functional>
#include <span>
#include <vector>
#ifdef __SSE2__
#include <emmintrin.h>
#endif

#include "ballast/shape/convex_polyhedron.h"

namespace ballast::detail {

// The box around points added one by one (the clippers' boxes after a cut).
class BoxAccumulator {
 public:
  explicit BoxAccumulator(const Vec3& p) {
#ifdef __SSE2__
    xy0_ = xy1_ = _mm_loadu_pd(p.data());
#else
    lo_ = hi_ = p;
#endif
    z0_ = z1_ = p.z();
  }
  void add(const Vec3& p) {
#ifdef __SSE2__
    // x and y side by side in one register (SSE2 is part of x86-64): half the min/max instructions.
    // _mm_min_pd(p, m) is p < m ? p : m, exactly std::min(m, p).
    const __m128d xy = _mm_loadu_pd(p.data());
    xy0_ = _mm_min_pd(xy, xy0_);
    xy1_ = _mm_max_pd(xy, xy1_);
#else
    lo_.x() = std::min(lo_.x(), p.x()); hi_.x() = std::max(hi_.x(), p.x());
    lo_.y() = std::min(lo_.y(), p.y()); hi_.y() = std::max(hi_.y(), p.y());
#endif
    z0_ = std::min(z0_, p.z());
    z1_ = std::max(z1_, p.z());
  }
  void store(Vec3& lo, Vec3& hi) const {
#ifdef __SSE2__
    _mm_storeu_pd(lo.data(), xy0_);
    _mm_storeu_pd(hi.data(), xy1_);
#else
    lo = lo_;
    hi = hi_;
#endif
    lo.z() = z0_;
    hi.z() = z1_;
  }

 private:
#ifdef __SSE2__
  __m128d xy0_, xy1_;
#else
  Vec3 lo_, hi_;
#endif
  double z0_, z1_;
};

class PolytopeClipper {
 public:
  // The axis-aligned box [lo, hi]; its faces get labels -1 (−x), -2 (+x), -3 (−y), -4 (+y), -5 (−z), -6 (+z).
  void set_box(const Vec3& lo, const Vec3& hi);
  // A copy of the polyhedron; face f gets label f + label_offset.
  void set_polyhedron(const ConvexPolyhedron& p) {
    set_polyhedron(p.vertices(), p.face_start(), p.face_indices(), p.face_neighbours(), 0, p.bounds());
  }
  void set_polyhedron(std::span<const Vec3> vertices, std::span<const int> face_start, std::span<const int> face_indices,
                      std::span<const int> face_neighbours, int label_offset, const Aabb& bounds);

  // Keeps the part with n·x - d <= 0 (n need not be unit; eps is in the units of n·x - d).
  // The new face gets `label`. Returns false when nothing with volume is left (the polytope is emptied).
  bool clip(const Vec3& n, double d, int label, double eps);

  bool empty() const { return cur_->nf == 0; }
  // How far the plane reaches into the box around the vertices (> 0: it may cut).
  double box_reach(const Vec3& n, double d) const { return box_reach_of(lo_, hi_, n, d); }
  static double box_reach_of(const Vec3& lo, const Vec3& hi, const Vec3& n, double d) {
    // max of the two corner products is the support along each axis (hi >= lo), and compiles to
    // maxsd: the sign of n is unpredictable.
    return std::max(n.x() * hi.x(), n.x() * lo.x()) + std::max(n.y() * hi.y(), n.y() * lo.y()) +
           std::max(n.z() * hi.z(), n.z() * lo.z()) - d;
  }
  int num_faces() const { return cur_->nf; }
  int face_label(int f) const { return cur_->face_label[f]; }
  int loop_begin(int f) const { return cur_->face_start[f]; }
  int loop_end(int f) const { return cur_->face_start[f + 1]; }
  int loop_vertex(int k) const { return cur_->loop_vertex[k]; }
  int loop_neighbour(int k) const { return cur_->loop_neighbour[k]; }  // label of the face across edge k -> k+1
  std::span<const Vec3> positions() const { return {cur_->pos.data(), static_cast<size_t>(cur_->nv)}; }
  // True when some face is still labelled in [lo, hi] (used to detect unbounded half-space sets).
  bool has_label_in(int lo, int hi) const;

  // Exact volume and centroid of the current polytope (fan triangulation of each face).
  void volume_and_centroid(double& volume, Vec3& centroid) const;

  // The current polytope as vertex list and face loops (labels in face_labels).
  void extract(std::vector<Vec3>& vertices, std::vector<std::vector<int>>& faces, std::vector<int>& face_labels) const;

 private:
  struct Polytope {
    std::vector<Vec3> pos;
    std::vector<int> face_start{0}, face_label, loop_vertex, loop_neighbour;
    int nv = 0, nf = 0, nl = 0;
    void clear() { nv = nf = nl = 0; }
    // Room for v vertices, f faces and l loop entries; grows with slack, never shrinks.
    void reserve(int v, int f, int l) {
      if (static_cast<size_t>(v) > pos.size() || static_cast<size_t>(f) >= face_start.size() ||
          static_cast<size_t>(f) > face_label.size() || static_cast<size_t>(l) > loop_vertex.size() ||
          static_cast<size_t>(l) > loop_neighbour.size())
        grow(v, f, l);
    }
    void grow(int v, int f, int l);
  };

  void update_bounds();
  void classify(const Vec3* points, int n, const Vec3& normal, double d, double eps, int& n_in, int& n_out);
  void compact_kept(const Vec3* points, int n, Polytope& dst);
  template <class Neighbour>
  void cut_face(const int* lv, Neighbour nbr, int begin, int end, int face_label, const Vec3* src, Polytope& dst,
                int& w, int label);
  template <class Dropped>
  void relabel_on_edges(Polytope& dst, int nfo, int label, Dropped dropped);
  int cut_vertex(int a, int b, const Vec3* src, Vec3* dst);
  void collect_cap_edges(int label);
  bool close_cap(int label);
  void next_stamp(size_t edges);
  void make_empty() { cur_->clear(); }

  Polytope a_, b_;
  Polytope* cur_ = &a_;  // the polytope
  Polytope* nxt_ = &b_;  // the next one, built by clip() and then swapped in
  Vec3 lo_ = Vec3::Zero(), hi_ = Vec3::Zero();  // a box around cur_'s vertices

  // scratch, grow-only
  std::vector<double> dist_;
  std::vector<signed char> side_;
  std::vector<int> remap_;
  int n_new_ = 0;
  struct CapEdge { int from, to, neighbour; };
  std::vector<CapEdge> cap_;
  std::vector<int> cap_next_;
  std::vector<int> removed_labels_, on_edges_;
  // Crossing points of this clip, by edge (open addressing); entries of older clips are stale by
  // their stamp. Sized to at least twice the number of edges, so it never fills.
  struct CutSlot { int a = 0, b = 0, v = 0; unsigned stamp = 0; };
  std::vector<CutSlot> cut_table_;
  unsigned cut_mask_ = 0;
  unsigned stamp_ = 0;
};

}  // namespace ballast::detail
