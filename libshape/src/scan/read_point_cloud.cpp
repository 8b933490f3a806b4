// The only translation unit that includes PCL.
#include "ballast/shape/scan/read_point_cloud.h"

#include <pcl/console/print.h>
#include <pcl/features/normal_3d.h>
#include <pcl/filters/statistical_outlier_removal.h>
#include <pcl/io/pcd_io.h>
#include <pcl/point_types.h>
#include <pcl/search/kdtree.h>

#include <filesystem>

#include "ballast/shape/io/input_file.h"
#include "ballast/shape/io/io_error.h"
#include "ballast/shape/scan/pcd_header.h"

namespace ballast::scan {

namespace {
// PCL prints its own warnings and errors on stderr; ours are the one line per problem, so PCL is silenced
// for the whole program (its verbosity is process-wide).
[[maybe_unused]] const bool kPclSilenced = (pcl::console::setVerbosityLevel(pcl::console::L_ALWAYS), true);
}  // namespace

TriangleMesh read_pcd(const std::string& path, std::vector<std::string>& warnings) {
  // PCL trusts the header (it allocates what POINTS claims, and crashes on a header without fields):
  // our own check of the header and the data comes first (pcd_header.h).
  check_pcd(path, io::read_input_file(path));
  pcl::PCLPointCloud2 blob;
  pcl::PCDReader reader;
  Eigen::Vector4f origin;
  Eigen::Quaternionf orientation;
  int version = 0;
  if (reader.read(path, blob, origin, orientation, version) < 0 || blob.data.empty())
    throw io::IoError(path + ": cannot read as PCD (expected a PCD header with FIELDS x y z and a DATA section)");
  pcl::PointCloud<pcl::PointXYZ> cloud;
  pcl::fromPCLPointCloud2(blob, cloud);
  TriangleMesh mesh;
  int bad = 0;
  for (const auto& p : cloud.points) {
    const Vec3 v(p.x, p.y, p.z);
    if (v.allFinite()) mesh.vertices.push_back(v);
    else ++bad;
  }
  if (bad) warnings.push_back(std::to_string(bad) + " points with NaN or infinite coordinates skipped");
  if (mesh.vertices.empty()) throw io::IoError(path + ": no finite points in the PCD file");
  return mesh;
}

int clean_point_cloud(TriangleMesh& cloud, int k_neighbours, double stddev_mult) {
  pcl::PointCloud<pcl::PointXYZ>::Ptr in(new pcl::PointCloud<pcl::PointXYZ>), out(new pcl::PointCloud<pcl::PointXYZ>);
  for (const Vec3& v : cloud.vertices) in->push_back(pcl::PointXYZ(static_cast<float>(v.x()), static_cast<float>(v.y()), static_cast<float>(v.z())));
  int removed = 0;
  if (static_cast<int>(in->size()) > 4 * k_neighbours) {
    pcl::StatisticalOutlierRemoval<pcl::PointXYZ> sor;
    sor.setInputCloud(in);
    sor.setMeanK(k_neighbours);
    sor.setStddevMulThresh(stddev_mult);
    sor.filter(*out);
    removed = static_cast<int>(in->size() - out->size());
  } else {
    *out = *in;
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
  return removed;
}

}  // namespace ballast::scan
