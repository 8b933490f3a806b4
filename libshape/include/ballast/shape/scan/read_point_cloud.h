// Point clouds through PCL (kept in its own translation unit: PCL headers are heavy): outlier removal
// and normal estimation. PCD files are read by our own reader (read_pcd.h).
#pragma once
#include <string>
#include <vector>

#include "ballast/shape/scan/scan_mesh.h"

namespace ballast::scan {

// Outlier removal, then normals by PCA of k neighbours (PCL NormalEstimation), turned away from the
// centroid. A point is an outlier if it is isolated (its mean distance to its k nearest neighbours
// exceeds spacing_factor times the median of that over the cloud) and its neighbours are not: it floats
// apart from the surface (details in read_point_cloud.cpp). A clean cloud loses nothing. (PCL's
// statistical rule, beyond mean + 2 sigma of the neighbour distances, takes the tail of any cloud: 1-4 %
// of clean ones.)
struct CloudCleaning {
  int removed = 0;
  std::vector<double> removed_distance;  // each removed point's distance to the nearest kept one, file units
};
CloudCleaning clean_point_cloud(TriangleMesh& cloud, int k_neighbours = 16, double spacing_factor = 2.0);

}  // namespace ballast::scan
