// From planar regions to a convex polyhedron: a robust least-squares plane per region (area-weighted
// PCA, refitted without the samples far from the plane, which are edge and corner samples), merging of
// near-coplanar planes, intersection of the half-spaces, then removal of the faces smaller than a
// fraction of the surface and of the smallest faces until at most max_faces remain. Where the regions
// do not close the shape (a missing side, an open scan), support planes of the scan's vertices in 26
// directions of its principal frame close it; they are reported.
#pragma once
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
  double rms = 0;       // of the region's kept samples, file units
  double weight = 0;    // area (or points) of the region's kept samples
  bool support = false; // a closing support plane, not fitted to a region
};

struct FitResult {
  ConvexPolyhedron polyhedron;
  std::vector<FittedPlane> planes;   // the planes that make faces, in face order of `polyhedron`
  int regions = 0, merged = 0, dropped_small = 0, dropped_for_max = 0, support_planes = 0;
  std::vector<std::string> warnings;
};

FitResult fit_polyhedron(const TriangleMesh& mesh, const Segmentation& seg, const FitParams& params);

// For rough, rounded (real) rocks where few cells are planar: max_faces planes clustered over all cells,
// Lloyd style (seeds: farthest-point sampling of the cell normals, at the cells' support; then each cell
// to the plane it is farthest in front of, each plane refitted by least squares to its cells), then the
// same small-face and max_faces pruning. Deterministic.
FitResult fit_polyhedron_by_clustering(const TriangleMesh& mesh, const Segmentation& seg, const FitParams& params);

// The share of the surface (cell weight) that the fit's planes explain: cells within the segmentation's
// distance of their face's plane and facing the same way. Low for rounded rocks.
double explained_fraction(const Segmentation& seg, const ConvexPolyhedron& poly);

}  // namespace ballast::scan
