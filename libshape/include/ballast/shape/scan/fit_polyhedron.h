// From planar regions to a convex polyhedron: a robust least-squares plane per region (area-weighted
// PCA, refitted without the samples far from the plane, which are edge and corner samples), merging of
// near-coplanar planes, intersection of the half-spaces, then removal of the faces smaller than a
// fraction of the surface and of the smallest faces until at most max_faces remain. Where the regions
// do not close the shape (a missing side, an open scan), support planes of the scan's vertices in 26
// directions of its principal frame close it; they are reported.
#pragma once
#include <limits>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "ballast/shape/convex_polyhedron.h"
#include "ballast/shape/scan/segment_planes.h"

namespace ballast::scan {

struct FitParams {
  int max_faces = 40;
  double min_face_fraction = 0.005;  // faces below this fraction of the polyhedron's surface are dropped
  double merge_angle_deg = 8;        // planes closer than this (and near each other) are merged
  double trim_sigmas = 2.5;          // refit without samples farther than this many noise rms
};

struct FittedPlane {
  Plane plane;
  double rms = 0;        // of the region's kept samples, file units
  double weight = 0;     // area (or points) of the region's kept samples
  bool support = false;  // a closing support plane, not fitted to a region
};

struct FitResult {
  ConvexPolyhedron polyhedron;
  std::vector<FittedPlane> planes;  // the planes that make faces, in face order of `polyhedron`
  int regions = 0, merged = 0, dropped_small = 0, dropped_for_max = 0, support_planes = 0;
  std::vector<std::string> warnings;
};

FitResult fit_polyhedron(const TriangleMesh& mesh, const Segmentation& seg, const FitParams& params);

// For rough, rounded (real) rocks where few cells are planar: max_faces planes clustered over all cells,
// Lloyd style (seeds: farthest-point sampling of the cell normals, at the cells' support; then each cell
// to the plane it is farthest in front of, each plane refitted by least squares to its cells), then the
// same small-face and max_faces pruning. Deterministic.
FitResult fit_polyhedron_by_clustering(const TriangleMesh& mesh, const Segmentation& seg, const FitParams& params);

// The samples it clusters with their unit normals and centroids, prepared once for several clusterings
// of one scan: the triangles (or points) if there are at most max_samples, else the segmentation's
// cells (fit_polyhedron_by_clustering(mesh, seg, params) takes cells above 200k).
struct ClusterSamples {
  std::vector<PlaneMoments> moments;
  std::vector<Vec3> normal, mean;
};
ClusterSamples cluster_samples(const TriangleMesh& mesh, const Segmentation& seg, size_t max_samples);
FitResult fit_polyhedron_by_clustering(const TriangleMesh& mesh, const ClusterSamples& samples,
                                       const FitParams& params);

// The share of the surface (cell weight) that the fit's planes explain: cells within the segmentation's
// distance of their face's plane and facing the same way. Low for rounded rocks.
double explained_fraction(const Segmentation& seg, const ConvexPolyhedron& poly);

// ---- The steps of the fit, in the order fit_polyhedron runs them (exposed for their unit tests) ----

// The one rule that gives a surface sample to a plane: the plane it lies farthest in front of (largest
// signed distance; for a convex body, the face it lies on, or nearest outside of). Planes with skip[i]
// set are not candidates. plane = -1 if there is none; ties go to the first.
struct PlaneChoice {
  int plane = -1;
  double signed_distance = -std::numeric_limits<double>::infinity();
};
PlaneChoice farthest_in_front(std::span<const Plane> planes, const Vec3& x, const std::vector<char>* skip = nullptr);

// That plane, if it explains a cell with mean x and unit mean normal: within max_distance of it and facing
// within acos(min_cos) of it. Else -1.
int explaining_plane(std::span<const Plane> planes, const Vec3& x, const Vec3& normal, double max_distance,
                     double min_cos, const std::vector<char>* skip = nullptr);

// Region planes refitted twice without the samples farther than keep_distance or facing away (edge and
// corner samples), then near-coplanar ones merged (closest pair first); `merged` counts the merges.
std::vector<FittedPlane> fit_region_planes(const TriangleMesh& mesh, const Segmentation& seg, const FitParams& params,
                                           double keep_distance, int& merged);

// Support planes of the scan's vertices in the 26 directions of the faces, edges and corners of a cube in
// the principal frame of the vertices (at the vertices' extreme in each direction), marked support.
std::vector<FittedPlane> scan_support_planes(const TriangleMesh& mesh);

// The half-spaces' intersection, or nothing if they are fewer than 4 or do not bound a polyhedron.
std::optional<ConvexPolyhedron> intersect_planes(const std::vector<FittedPlane>& planes);

// The intersection; if that fails and the support planes were not added yet, adds them (once per fit:
// support_added says so) and tries again.
std::optional<ConvexPolyhedron> close_with_support_planes(const TriangleMesh& mesh, std::vector<FittedPlane>& planes,
                                                          bool& support_added);

// Lloyd refinement over the segmentation's cells (as in variational shape approximation, with the convex
// shape's own partition): cells to planes by explaining_plane, planes refitted to their cells, rounds of
// new planes seeded by planar patches of cells no plane explains (a face the growing merged into a
// neighbour across a shallow edge). Support planes are kept as they are.
void refine_planes_over_cells(const Segmentation& seg, const FitParams& params, double keep_distance,
                              std::vector<FittedPlane>& planes);

// Only the planes that make a face of poly, in its face order.
void keep_face_making_planes(const ConvexPolyhedron& poly, std::vector<FittedPlane>& planes);

// Drops the faces the scan does not support (few cells explain them, or narrower than a surfel cell: a
// hole's rim, or the chamfer a scan's triangles cut along a sharp edge), least supported first, while the
// shape stays closed. Returns the number dropped.
int drop_unsupported_faces(const Segmentation& seg, double keep_distance, ConvexPolyhedron& poly,
                           std::vector<FittedPlane>& planes);

// Drops the smallest face while it is under params.min_face_fraction of the surface or there are more than
// params.max_faces, counting each in result.dropped_small or result.dropped_for_max; a face that cannot go
// without opening the shape stops it with a warning.
void drop_small_and_extra_faces(const TriangleMesh& mesh, const FitParams& params, bool& support_added,
                                ConvexPolyhedron& poly, std::vector<FittedPlane>& planes, FitResult& result);

// The planes to a polyhedron: closed (support planes if needed), refined over `refine`'s cells if given,
// then pruned by drop_unsupported_faces (with refine) and drop_small_and_extra_faces. Throws GeometryError if
// even the support planes do not close it.
FitResult close_and_prune(const TriangleMesh& mesh, const Segmentation* refine, std::vector<FittedPlane> planes,
                          const FitParams& params, double keep_distance, FitResult result);

}  // namespace ballast::scan
