// Segmentation of a scan into near-planar regions, deterministic and resolution-independent.
//
// The surface is first summarised in a uniform grid of "surfels" (cell size relative to r_eq and to
// the mesh resolution): per cell, the area-weighted sums of triangle centroids, second moments and
// oriented normals (for a point cloud: points and estimated normals, unit weight). Averaging over a
// cell beats the per-triangle normal noise of dense noisy scans, and makes the cost after the single
// pass over the triangles independent of their number. Regions then grow over the 26-neighbourhood of
// cells, from the flattest cell first (ties by cell index, so the result is deterministic), accepting
// a cell whose mean normal is within `angle_deg` of the region's plane and whose centroid is within
// `distance` of it. Thresholds are relative to r_eq and to the estimated noise.
#pragma once
#include <vector>

#include "ballast/shape/scan/scan_mesh.h"

namespace ballast::scan {

// Area-weighted first and second moments of a set of surface samples, and their oriented normal sum.
struct PlaneMoments {
  double weight = 0;
  Vec3 sum = Vec3::Zero();
  Mat3 second = Mat3::Zero();  // sum of w x x^T (plus each triangle's own spread)
  Vec3 normal_sum = Vec3::Zero();

  void add(const PlaneMoments& o) {
    weight += o.weight;
    sum += o.sum;
    second += o.second;
    normal_sum += o.normal_sum;
  }
  Vec3 mean() const { return sum / weight; }
  // Least-squares plane (smallest principal axis of the covariance), oriented along normal_sum.
  // rms_out: the root-mean-square distance of the samples to it.
  Plane fit(double* rms_out = nullptr) const;
};

struct SegmentParams {
  double r_eq = 1;             // size scale, file-independent (metres in practice)
  double cell = 0;             // surfel cell size; 0 = automatic
  double angle_deg = 15;       // normal test for growing
  double distance = 0;         // plane-distance test; 0 = automatic (from the estimated noise)
  double min_region_fraction = 0.002;  // regions below this fraction of the surface are dropped
};

struct Region {
  PlaneMoments moments;        // over the samples of the region's cells
  Plane plane;
  double rms = 0;
  std::vector<int> cells;
};

struct Segmentation {
  double cell = 0, distance = 0, noise = 0;  // the values used; noise = estimated surface noise (rms)
  double total_weight = 0;                   // surface area (mesh) or point count (cloud)
  std::vector<Region> regions;
  std::vector<int> sample_cell;              // per triangle (mesh) or point (cloud): its cell
  std::vector<int> cell_region;              // per cell: region or -1
  // The cells themselves, for the refinement in fit_polyhedron: their moments, unit mean normals and
  // occupied 26-neighbours (cell_neighbours[cell_neighbour_start[c] .. cell_neighbour_start[c + 1])).
  std::vector<PlaneMoments> cells;
  std::vector<Vec3> cell_normal;
  std::vector<int> cell_neighbour_start, cell_neighbours;
};

Segmentation segment_planes(const TriangleMesh& mesh, const SegmentParams& params);

}  // namespace ballast::scan
