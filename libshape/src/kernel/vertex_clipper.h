// VertexClipper: the engine of the overlap of two rocks. A convex polytope stored by its vertices,
// each of degree 3, cut by planes in time proportional to the vertices it keeps.
//
// Each vertex holds its three neighbours counter-clockwise seen from outside and, per edge, the face
// on the left of the edge leaving it (so edge j runs between face f[j] on its left and f[(j+2)%3] on
// its right). Faces are local ids with a label each (which plane made them), so the edges between a
// face of one body and a face of the other, the surface-crossing segments, stay known.
// Why vertices and not face loops (PolytopeClipper): a cut works in place on the edges of the
// vertices it removes, each crossed edge once, and what it decides per vertex or edge becomes data
// (selects and indexed stores), not branches; the cap's edges are found through two small per-face
// tables instead of a hash of crossing points, and nothing walks around faces. The vertices kept
// keep their storage; a list says which are live.
// Input vertices of degree d > 3 become chains of d - 2 coincident vertices joined by zero-length
// edges; a cut never crosses such an edge (its ends have the same distance), so they only cost a
// few more vertices. Vertices within `eps` of a plane are kept; an edge from one of them to a vertex
// outside gets a new vertex at (almost) the same place, which changes volumes by O(eps * area) and
// may add crossing segments of zero length.
#pragma once
#include <span>
#include <vector>

#include "ballast/shape/intersection.h"
#include "kernel/polytope_clipper.h"

namespace ballast::detail {

class VertexClipper {
 public:
  // The polyhedron (face loops as in PolyhedronView, face f labelled f + label_offset) cut by the
  // plane n·x - d <= 0 with label `label`, visiting only the vertices it keeps. Returns false when
  // no vertex lies strictly inside the plane: the plane separates (decided on every vertex with eps).
  bool set_clipped_polyhedron(std::span<const Vec3> vertices, std::span<const int> face_start,
                              std::span<const int> face_indices, std::span<const int> face_neighbours,
                              std::span<const int> vertex_face_start, std::span<const int> vertex_faces,
                              int label_offset, const Aabb& bounds, const Vec3& n, double d, int label, double eps);

  // Keeps the part with n·x - d <= 0; the new face gets `label`. Returns false when nothing with
  // volume is left (no vertex strictly inside).
  bool clip(const Vec3& n, double d, int label, double eps);

  // How far the plane reaches into the box around the vertices (> 0: it may cut).
  double box_reach(const Vec3& n, double d) const { return PolytopeClipper::box_reach_of(lo_, hi_, n, d); }

  // Exact volume and centroid (each face fanned from one of its vertices).
  void volume_and_centroid(double& volume, Vec3& centroid);

  // The edges with a face labelled below na on their left and one labelled na or above on their
  // right: where the surface of body A (labels [0, na)) crosses that of body B.
  void crossings(int na, std::vector<CrossingSegment>& out);

 private:
  struct Node {
    int n[3];  // neighbours, counter-clockwise seen from outside
    int f[3];  // local face on the left of the edge to n[j]
  };
  struct Piece {
    std::vector<Vec3> pos;
    std::vector<Node> node;
    std::vector<int> live;  // the vertices in use (a cut drops some and appends new ones)
    int nv = 0;             // vertices stored, live or not
    int n_live = 0;
    void reserve(int v) {
      if (static_cast<size_t>(v) > pos.size()) grow(v);
    }
    void grow(int v);
    void set_all(int n);  // vertices 0..n-1, all live
  };

  int classify(const Vec3* points, int n, const Vec3& normal, double d, double eps);
  void set_faces(int count, int label_offset);
  int new_face(int label);
  int build_cut(const Vec3* src_pos, const Node* src, int nk, Piece& dst, int cap);
  void link_cap(Piece& dst, int first, int end);
  void walk_cap(Piece& dst, int first, int end);
  void set_polyhedron_split(std::span<const Vec3> vertices, std::span<const int> face_start,
                            std::span<const int> face_indices, std::span<const int> face_neighbours,
                            std::span<const int> vertex_face_start);
  void make_empty() { piece_.nv = piece_.n_live = 0; }

  Piece piece_;
  Vec3 lo_ = Vec3::Zero(), hi_ = Vec3::Zero();  // the box around the live vertices

  // Per local face: its label, and scratch for linking a cap and for the volume.
  std::vector<int> label_, link_left_, link_right_, anchor_;
  int nf_ = 0;

  // Per vertex of the polytope being cut, grow-only: the signed distances; the first cut's kept
  // vertices in order and each vertex's index among them (-1: outside), and per new vertex the edge
  // it lies on (3 * kept index + slot); clip()'s list of the vertices outside (in kept_) and their
  // mark (-1 in remap_).
  std::vector<double> dist_;
  std::vector<int> kept_, remap_, leaving_;
  // The input polyhedron's kept vertices as nodes (input indices).
  std::vector<Node> input_;
  // Inputs with vertices of degree > 3: each vertex's edges (target, face on the left, face on the
  // right) binned by vertex_face_start, and the first vertex of each one's chain.
  std::vector<int> count_, edge_to_, edge_left_, edge_right_, first_member_;
  std::vector<Vec3> relative_;  // positions relative to a vertex, for the volume
  std::vector<int> crossing_;    // 3 * vertex + edge of the crossing segments
};

}  // namespace ballast::detail
