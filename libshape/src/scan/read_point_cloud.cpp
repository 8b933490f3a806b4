// The only translation unit that includes PCL.
#include "ballast/shape/scan/read_point_cloud.h"

#include <pcl/console/print.h>
#include <pcl/features/normal_3d.h>
#include <pcl/kdtree/kdtree_flann.h>
#include <pcl/point_types.h>
#include <pcl/search/kdtree.h>

#include <algorithm>
#include <cmath>
#include <filesystem>

namespace ballast::scan {

namespace {
// PCL prints its own warnings and errors on stderr; ours are the one line per problem, so PCL is silenced
// for the whole program (its verbosity is process-wide).
[[maybe_unused]] const bool kPclSilenced = (pcl::console::setVerbosityLevel(pcl::console::L_ALWAYS), true);
}  // namespace

namespace {

// An isolated point (mean distance to its neighbours over spacing_factor times the cloud's median) is
// an outlier if that distance is also over kLocalFactor times the median of its neighbours' own: a
// point where the cloud is sparse (a scanner's vertices spread thin at a corner) has sparse neighbours
// too, at most 1.5 times as far on the synthetic scans' vertices; a point floating off a surface has
// neighbours on it, each among close others. Outliers whose neighbours are outliers too show once the
// others are gone: the passes repeat until none is removed.
constexpr double kLocalFactor = 1.8;
constexpr int kMaxPasses = 4;

using Cloud = pcl::PointCloud<pcl::PointXYZ>;

// The indices of `cloud`'s outliers.
std::vector<size_t> find_outliers(const Cloud::Ptr& cloud, int k, double spacing_factor) {
  std::vector<size_t> outliers;
  if (static_cast<int>(cloud->size()) <= 4 * k) return outliers;
  pcl::KdTreeFLANN<pcl::PointXYZ> tree;
  tree.setInputCloud(cloud);
  std::vector<std::vector<int>> neighbours(cloud->size());
  std::vector<float> distance2(k + 1);
  std::vector<double> mean_distance(cloud->size());
  for (size_t i = 0; i < cloud->size(); ++i) {
    tree.nearestKSearch((*cloud)[i], k + 1, neighbours[i], distance2);  // the point itself among them, at 0
    double sum = 0;
    for (float d2 : distance2) sum += std::sqrt(static_cast<double>(d2));
    mean_distance[i] = sum / k;
  }
  std::vector<double> sorted = mean_distance;
  std::nth_element(sorted.begin(), sorted.begin() + sorted.size() / 2, sorted.end());
  const double isolated = spacing_factor * sorted[sorted.size() / 2];
  for (size_t i = 0; i < cloud->size(); ++i) {
    if (!(mean_distance[i] > isolated)) continue;
    std::vector<double> around;
    for (int j : neighbours[i])
      if (j != static_cast<int>(i)) around.push_back(mean_distance[j]);
    std::nth_element(around.begin(), around.begin() + around.size() / 2, around.end());
    if (mean_distance[i] > kLocalFactor * around[around.size() / 2]) outliers.push_back(i);
  }
  return outliers;
}

}  // namespace

CloudCleaning clean_point_cloud(TriangleMesh& cloud, int k_neighbours, double spacing_factor) {
  Cloud::Ptr in(new Cloud), out(new Cloud);
  for (const Vec3& v : cloud.vertices)
    in->push_back(pcl::PointXYZ(static_cast<float>(v.x()), static_cast<float>(v.y()), static_cast<float>(v.z())));
  CloudCleaning cleaning;
  *out = *in;
  Cloud removed;
  for (int pass = 0; pass < kMaxPasses; ++pass) {
    const std::vector<size_t> outliers = find_outliers(out, k_neighbours, spacing_factor);
    if (outliers.empty()) break;
    Cloud kept;
    size_t next = 0;
    for (size_t i = 0; i < out->size(); ++i) {
      const bool outlier = next < outliers.size() && outliers[next] == i;
      (outlier ? removed : kept).push_back((*out)[i]);
      next += outlier ? 1 : 0;
    }
    *out = std::move(kept);
  }
  cleaning.removed = static_cast<int>(removed.size());
  if (!removed.empty() && !out->empty()) {
    pcl::KdTreeFLANN<pcl::PointXYZ> tree;
    tree.setInputCloud(out);
    std::vector<int> index(1);
    std::vector<float> distance2(1);
    for (const auto& p : removed.points) {
      tree.nearestKSearch(p, 1, index, distance2);
      cleaning.removed_distance.push_back(std::sqrt(static_cast<double>(distance2[0])));
    }
  }
  pcl::NormalEstimation<pcl::PointXYZ, pcl::Normal> ne;
  pcl::search::KdTree<pcl::PointXYZ>::Ptr tree(new pcl::search::KdTree<pcl::PointXYZ>);
  ne.setInputCloud(out);
  ne.setSearchMethod(tree);
  ne.setKSearch(std::min<int>(k_neighbours, static_cast<int>(out->size()) - 1));
  pcl::PointCloud<pcl::Normal> normals;
  ne.compute(normals);
  Vec3 centroid = Vec3::Zero();
  for (const auto& p : out->points) centroid += Vec3(p.x, p.y, p.z);
  centroid /= std::max<size_t>(1, out->size());
  cloud.vertices.clear();
  cloud.normals.clear();
  for (size_t i = 0; i < out->size(); ++i) {
    const Vec3 p((*out)[i].x, (*out)[i].y, (*out)[i].z);
    Vec3 n(normals[i].normal_x, normals[i].normal_y, normals[i].normal_z);
    if (!n.allFinite()) n = (p - centroid).normalized();
    if (n.dot(p - centroid) < 0) n = -n;  // outward for a roughly convex rock
    cloud.vertices.push_back(p);
    cloud.normals.push_back(n);
  }
  return cleaning;
}

}  // namespace ballast::scan
