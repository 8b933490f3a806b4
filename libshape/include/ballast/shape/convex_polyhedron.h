// ConvexPolyhedron: the one shape of the project. Immutable once built; every constructor validates.
//
// Storage: vertices, faces as counter-clockwise (seen from outside) loops of vertex indices, and one
// outward plane per face. Mass properties are exact (divergence theorem over a tetrahedral
// decomposition) and computed once at construction, for unit density: multiply by the density to get
// mass and inertia. Tolerances are relative to the polyhedron's size (bounding-box diagonal).
#pragma once
#include <optional>
#include <span>
#include <utility>
#include <vector>

#include "ballast/shape/types.h"

namespace ballast {

struct MassProperties {
  double volume = 0.0;           // m^3
  Vec3 centroid = Vec3::Zero();  // m
  Mat3 inertia = Mat3::Zero();   // about the centroid, unit density: kg m^2 per (kg/m^3), i.e. m^5
  Vec3 principal_moments = Vec3::Zero();  // eigenvalues of `inertia`, ascending
  Mat3 principal_axes = Mat3::Identity();  // columns: unit eigenvectors matching principal_moments, right-handed
  double surface_area = 0.0;     // m^2
  double r_eq = 0.0;             // radius of the sphere of equal volume, (3V/4pi)^(1/3), m
};

class ConvexPolyhedron {
 public:
  // Relative tolerance used to decide planarity, convexity and coincidence (times the size).
  static constexpr double kRelTol = 1e-8;

  ConvexPolyhedron() = default;

  // Convex hull of the points (exact predicates). Coplanar hull triangles are merged into polygons.
  // Errors: fewer than 4 points, NaN/infinite coordinates, all points coplanar (or collinear/equal).
  static ConvexPolyhedron from_points(std::span<const Vec3> points);

  // Intersection of the half-spaces n·x <= d (normals need not be unit). Redundant planes are dropped.
  // Errors: NaN/infinite or zero normals, fewer than 4 planes, an unbounded, empty or flat intersection.
  static ConvexPolyhedron from_halfspaces(std::span<const Plane> planes);

  // From vertices and polygon faces; validated: indices in range, each face a simple planar polygon,
  // closed and manifold (each edge in exactly two faces, opposite directions), genus 0, convex,
  // outward (counter-clockwise seen from outside). The first violation is named in the error.
  static ConvexPolyhedron from_mesh(std::vector<Vec3> vertices, const std::vector<std::vector<int>>& faces);

  // --- topology and geometry
  const std::vector<Vec3>& vertices() const { return vertices_; }
  int num_vertices() const { return static_cast<int>(vertices_.size()); }
  int num_faces() const { return static_cast<int>(planes_.size()); }
  int num_edges() const { return static_cast<int>(face_indices_.size()) / 2; }
  std::span<const int> face(int f) const {
    return {face_indices_.data() + face_start_[f], static_cast<size_t>(face_start_[f + 1] - face_start_[f])};
  }
  const std::vector<Plane>& planes() const { return planes_; }
  const std::vector<int>& face_start() const { return face_start_; }
  const std::vector<int>& face_indices() const { return face_indices_; }
  // Per entry of face_indices(): the face across the edge from that vertex to the next in its loop.
  const std::vector<int>& face_neighbours() const { return face_neighbours_; }
  // The faces around each vertex: vertex_faces()[vertex_face_start()[v] .. vertex_face_start()[v+1]).
  const std::vector<int>& vertex_face_start() const { return vertex_face_start_; }
  const std::vector<int>& vertex_faces() const { return vertex_faces_; }
  std::vector<std::vector<int>> faces() const;
  double face_area(int f) const;
  const Aabb& bounds() const { return bounds_; }
  // Bounding-box diagonal: the length every relative tolerance is multiplied by.
  double length_scale() const { return bounds_.diagonal(); }
  bool empty() const { return vertices_.empty(); }

  // --- mass properties (unit density)
  const MassProperties& mass() const { return mass_; }
  double volume() const { return mass_.volume; }
  const Vec3& centroid() const { return mass_.centroid; }
  double r_eq() const { return mass_.r_eq; }
  double surface_area() const { return mass_.surface_area; }
  // Volume again by a method independent of the tetrahedral one (the divergence theorem with the
  // field (x - c_x, 0, 0) over the faces). For checks.
  double volume_by_divergence() const;

  // --- rigid and affine maps (faces and planes follow; mass properties are recomputed exactly)
  ConvexPolyhedron transformed(const Mat3& rotation, const Vec3& translation) const;  // x -> R x + t
  ConvexPolyhedron translated(const Vec3& t) const { return transformed(Mat3::Identity(), t); }
  ConvexPolyhedron scaled(const Vec3& factors) const;  // per-axis scaling about the origin (factors > 0)
  // The same shape with its centroid at the origin and its principal axes along x, y, z (ascending
  // moments). Returns the rotation R and translation t with original = R * result + t.
  ConvexPolyhedron in_principal_frame(Mat3* rotation = nullptr, Vec3* translation = nullptr) const;

  // --- cutting
  // Splits by the plane: first = part with n·x <= d, second = part with n·x >= d. A part that would be
  // empty (or thinner than the tolerance) is std::nullopt. The two parts share the cut face exactly.
  std::pair<std::optional<ConvexPolyhedron>, std::optional<ConvexPolyhedron>> cut(const Plane& plane) const;

  // Signed distance to the boundary's support: max over faces of n·x - d (<= 0 inside).
  double max_plane_distance(const Vec3& x) const;
  bool contains(const Vec3& x, double rel_tol = kRelTol) const {
    return max_plane_distance(x) <= rel_tol * length_scale();
  }

  // Restores a polyhedron saved with its planes (checkpoints): vertices, face loops and planes are
  // kept exactly as given (no merging or refitting), then validated like from_mesh, so that a saved
  // and restored polyhedron is bit for bit the original.
  static ConvexPolyhedron restore(std::vector<Vec3> vertices, const std::vector<std::vector<int>>& faces,
                                  std::vector<Plane> planes);

  // Builds from already-consistent data produced inside the library (clipping results). Welds
  // vertices closer than the tolerance, drops degenerate faces, then validates like from_mesh.
  static ConvexPolyhedron from_clipped(std::vector<Vec3> vertices, std::vector<std::vector<int>> faces,
                                       std::vector<Plane> face_planes);

 private:
  // Planes (unless keep_planes), bounds, mass properties; with validate, planarity and convexity.
  void finish(bool validate, bool keep_planes = false);

  std::vector<Vec3> vertices_;
  std::vector<int> face_start_{0};
  std::vector<int> face_indices_;
  std::vector<int> face_neighbours_;
  std::vector<int> vertex_face_start_, vertex_faces_;
  std::vector<Plane> planes_;
  Aabb bounds_;
  MassProperties mass_;
};

}  // namespace ballast
