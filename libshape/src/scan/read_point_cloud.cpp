// The only translation unit that includes PCL (and FLANN, which PCL's kd-tree wraps).
#include "ballast/shape/scan/read_point_cloud.h"

#include <flann/algorithms/dist.h>
#include <flann/algorithms/kdtree_single_index.h>
#include <pcl/console/print.h>
#include <pcl/features/normal_3d.h>
#include <pcl/point_types.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>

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

// The k nearest points of a cloud to each of many queries, nearest first, in one batch: FLANN's
// kd-tree with the settings of PCL's KdTreeFLANN (15 points per leaf, exact search, sorted), so the
// neighbours are those PCL finds. PCL's KdTreeFLANN asks FLANN one query at a time, and FLANN opens an
// OpenMP parallel region per query: on a 13 500-point cloud that overhead was half the conversion.
class Neighbours {
 public:
  explicit Neighbours(const Cloud& cloud) : xyz_(3 * cloud.size()) {
    if (cloud.empty()) return;  // never searched: the callers search only clouds of several points
    for (size_t i = 0; i < cloud.size(); ++i) {
      xyz_[3 * i] = cloud[i].x;
      xyz_[3 * i + 1] = cloud[i].y;
      xyz_[3 * i + 2] = cloud[i].z;
    }
    index_ = std::make_unique<Index>(flann::Matrix<float>(xyz_.data(), cloud.size(), 3), flann::KDTreeSingleIndexParams(15));
    index_->buildIndex();
  }
  // Row q of `index` and `distance2`: the k nearest to query q (a query in the cloud finds itself first).
  void search(const Cloud& queries, int k, std::vector<size_t>& index, std::vector<float>& distance2) const {
    std::vector<float> q(3 * queries.size());
    for (size_t i = 0; i < queries.size(); ++i) {
      q[3 * i] = queries[i].x;
      q[3 * i + 1] = queries[i].y;
      q[3 * i + 2] = queries[i].z;
    }
    index.assign(queries.size() * k, 0);
    distance2.assign(queries.size() * k, 0.0f);
    flann::Matrix<size_t> index_rows(index.data(), queries.size(), k);
    flann::Matrix<float> distance_rows(distance2.data(), queries.size(), k);
    index_->knnSearch(flann::Matrix<float>(q.data(), queries.size(), 3), index_rows, distance_rows, k,
                      flann::SearchParams(-1, 0.0f));
  }

 private:
  using Index = flann::KDTreeSingleIndex<flann::L2_Simple<float>>;
  std::vector<float> xyz_;
  std::unique_ptr<Index> index_;
};

// The indices of `cloud`'s outliers; `tree` holds the same cloud.
std::vector<size_t> find_outliers(const Cloud& cloud, const Neighbours& tree, int k, double spacing_factor) {
  std::vector<size_t> outliers;
  if (static_cast<int>(cloud.size()) <= 4 * k) return outliers;
  std::vector<size_t> neighbours;  // k + 1 per point: the point itself among them, at 0
  std::vector<float> distance2;
  tree.search(cloud, k + 1, neighbours, distance2);
  std::vector<double> mean_distance(cloud.size());
  for (size_t i = 0; i < cloud.size(); ++i) {
    double sum = 0;
    for (int j = 0; j <= k; ++j) sum += std::sqrt(static_cast<double>(distance2[i * (k + 1) + j]));
    mean_distance[i] = sum / k;
  }
  std::vector<double> sorted = mean_distance;
  std::nth_element(sorted.begin(), sorted.begin() + sorted.size() / 2, sorted.end());
  const double isolated = spacing_factor * sorted[sorted.size() / 2];
  for (size_t i = 0; i < cloud.size(); ++i) {
    if (!(mean_distance[i] > isolated)) continue;
    std::vector<double> around;
    for (int j = 0; j <= k; ++j)
      if (neighbours[i * (k + 1) + j] != i) around.push_back(mean_distance[neighbours[i * (k + 1) + j]]);
    std::nth_element(around.begin(), around.begin() + around.size() / 2, around.end());
    if (mean_distance[i] > kLocalFactor * around[around.size() / 2]) outliers.push_back(i);
  }
  return outliers;
}

}  // namespace

CloudCleaning clean_point_cloud(TriangleMesh& cloud, int k_neighbours, double spacing_factor) {
  Cloud out;
  for (const Vec3& v : cloud.vertices)
    out.push_back(pcl::PointXYZ(static_cast<float>(v.x()), static_cast<float>(v.y()), static_cast<float>(v.z())));
  CloudCleaning cleaning;
  Cloud removed;
  // The tree of the kept points: after a pass that removes nothing it is the final cloud's.
  auto tree = std::make_unique<Neighbours>(out);
  for (int pass = 0; pass < kMaxPasses; ++pass) {
    const std::vector<size_t> outliers = find_outliers(out, *tree, k_neighbours, spacing_factor);
    if (outliers.empty()) break;
    Cloud kept;
    size_t next = 0;
    for (size_t i = 0; i < out.size(); ++i) {
      const bool outlier = next < outliers.size() && outliers[next] == i;
      (outlier ? removed : kept).push_back(out[i]);
      next += outlier ? 1 : 0;
    }
    out = std::move(kept);
    tree = std::make_unique<Neighbours>(out);
  }
  cleaning.removed = static_cast<int>(removed.size());
  std::vector<size_t> index;
  std::vector<float> distance2;
  if (!removed.empty() && !out.empty()) {
    tree->search(removed, 1, index, distance2);
    for (float d2 : distance2) cleaning.removed_distance.push_back(std::sqrt(static_cast<double>(d2)));
  }
  // Normals as PCL's NormalEstimation computes them (the plane of the k nearest, the point included).
  const int k = std::min<int>(k_neighbours, static_cast<int>(out.size()) - 1);
  if (k > 0) tree->search(out, k, index, distance2);
  Vec3 centroid = Vec3::Zero();
  for (const auto& p : out.points) centroid += Vec3(p.x, p.y, p.z);
  centroid /= std::max<size_t>(1, out.size());
  cloud.vertices.clear();
  cloud.normals.clear();
  pcl::Indices patch(std::max(k, 0));
  for (size_t i = 0; i < out.size(); ++i) {
    const Vec3 p(out[i].x, out[i].y, out[i].z);
    for (int j = 0; j < k; ++j) patch[j] = static_cast<pcl::index_t>(index[i * k + j]);
    Eigen::Vector4f plane;
    float curvature = 0;
    Vec3 n = Vec3::Constant(std::numeric_limits<double>::quiet_NaN());
    if (pcl::computePointNormal(out, patch, plane, curvature)) n = Vec3(plane[0], plane[1], plane[2]);
    if (!n.allFinite()) n = (p - centroid).normalized();
    if (n.dot(p - centroid) < 0) n = -n;  // outward for a roughly convex rock
    cloud.vertices.push_back(p);
    cloud.normals.push_back(n);
  }
  return cleaning;
}

}  // namespace ballast::scan
