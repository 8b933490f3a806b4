// Point clouds through PCL (kept in its own translation unit: PCL headers are heavy): reading PCD,
// statistical outlier removal and normal estimation.
#pragma once
#include <string>
#include <vector>

#include "ballast/shape/scan/scan_mesh.h"

namespace ballast::scan {

// The points (and normals, if the file has them) of a PCD file. io::IoError naming the file on failure.
TriangleMesh read_pcd(const std::string& path, std::vector<std::string>& warnings);

// Statistical outlier removal (PCL StatisticalOutlierRemoval: k neighbours, mean distance beyond
// mean + stddev_mult * sigma); then normals by PCA of k neighbours (PCL NormalEstimation), turned
// away from the centroid. Returns the number of points removed.
int clean_point_cloud(TriangleMesh& cloud, int k_neighbours = 16, double stddev_mult = 2.0);

}  // namespace ballast::scan
