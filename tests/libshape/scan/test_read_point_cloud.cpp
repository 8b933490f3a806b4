// Outlier removal of point clouds (clean_point_cloud): a clean cloud keeps every point of its surface,
// and points placed off the surface are the ones removed, each reported at its distance from the rest;
// the normals are PCL's NormalEstimation's.
#include <pcl/features/normal_3d.h>
#include <pcl/point_types.h>
#include <pcl/search/kdtree.h>

#include <catch2/catch.hpp>

#include "ballast/shape/scan/read_point_cloud.h"
#include "convert_support.h"

using namespace ballast;

TEST_CASE("clean_point_cloud: a clean synthetic cloud keeps every point", "[convert][scan]") {
  for (uint64_t seed : {51, 52, 53}) {
    const auto s = test::synthetic(seed, 10 + 5 * static_cast<int>(seed % 3), scan::ScanForm(seed % 3), 20000, 0.003);
    for (int points : {600, 1300, 5000}) {
      Rng rng(seed + points);
      scan::TriangleMesh cloud = scan::sample_point_cloud(s.mesh, points, rng);
      const scan::CloudCleaning c = scan::clean_point_cloud(cloud);
      INFO("seed " << seed << ", " << points << " points");
      CHECK(c.removed == 0);
      CHECK(c.removed_distance.empty());
      CHECK(cloud.vertices.size() == static_cast<size_t>(points));
      CHECK(cloud.normals.size() == cloud.vertices.size());
    }
    // The scan's own vertices, a cloud whose density follows the scanner's triangulation.
    scan::TriangleMesh vertices = s.mesh;
    vertices.triangles.clear();
    CHECK(scan::clean_point_cloud(vertices).removed == 0);
  }
}

TEST_CASE("clean_point_cloud: points off the surface are removed, at their distance", "[convert][scan]") {
  // A clean cloud of a convex rock and ten points at heights h = 0.3 .. 0.75 r_eq above face centres,
  // along the face normals: the nearest surface point of each is the face centre, h away, and the
  // nearest cloud point is within a point spacing of that.
  const auto s = test::synthetic(61, 12, scan::ScanForm::Equant, 20000, 0.0);
  const double r_eq = s.truth.r_eq();
  Rng rng(3);
  scan::TriangleMesh cloud = scan::sample_point_cloud(test::exact_scan(s.truth, 8), 3000, rng);
  const size_t clean = cloud.vertices.size();
  const double spacing = std::sqrt(s.truth.surface_area() / static_cast<double>(clean));
  std::vector<double> heights;
  for (int f = 0; f < 10; ++f) {
    Vec3 centre = Vec3::Zero();
    for (int v : s.truth.face(f)) centre += s.truth.vertices()[v];
    centre /= static_cast<double>(s.truth.face(f).size());
    heights.push_back((0.3 + 0.05 * f) * r_eq);
    cloud.vertices.push_back(centre + heights.back() * s.truth.planes()[f].n);
  }
  const scan::CloudCleaning c = scan::clean_point_cloud(cloud);
  CHECK(c.removed == 10);
  CHECK(cloud.vertices.size() == clean);
  REQUIRE(c.removed_distance.size() == 10);
  std::vector<double> got = c.removed_distance;
  std::sort(got.begin(), got.end());
  for (int i = 0; i < 10; ++i) {
    // float coordinates inside PCL: a relative 1e-6 slack; random gaps in the cloud: two spacings
    CHECK(got[i] >= heights[i] * (1 - 1e-6));
    CHECK(got[i] <= std::hypot(heights[i], 2 * spacing) * (1 + 1e-6));
  }
}

TEST_CASE("clean_point_cloud: the normals are PCL's NormalEstimation's, bit for bit", "[convert][scan]") {
  // clean_point_cloud searches FLANN in one batch, with the tree and search settings of PCL's
  // KdTreeFLANN; the oracle is PCL's own per-point search and normal (16 neighbours), turned outward by
  // the same rule. The scan's vertices, on a regular triangulation, have many neighbours at equal
  // distances: the two searches must break those ties alike.
  const auto s = test::synthetic(54, 14, scan::ScanForm::Flat, 8000, 0.002);
  Rng rng(9);
  scan::TriangleMesh vertices = s.mesh;
  vertices.triangles.clear();
  for (scan::TriangleMesh cloud : {scan::sample_point_cloud(s.mesh, 1500, rng), vertices}) {
    pcl::PointCloud<pcl::PointXYZ>::Ptr points(new pcl::PointCloud<pcl::PointXYZ>);
    for (const Vec3& v : cloud.vertices)
      points->push_back(pcl::PointXYZ(static_cast<float>(v.x()), static_cast<float>(v.y()), static_cast<float>(v.z())));
    pcl::NormalEstimation<pcl::PointXYZ, pcl::Normal> ne;
    ne.setInputCloud(points);
    ne.setSearchMethod(pcl::search::KdTree<pcl::PointXYZ>::Ptr(new pcl::search::KdTree<pcl::PointXYZ>));
    ne.setKSearch(16);
    pcl::PointCloud<pcl::Normal> normals;
    ne.compute(normals);

    const scan::CloudCleaning c = scan::clean_point_cloud(cloud);
    REQUIRE(c.removed == 0);
    REQUIRE(cloud.normals.size() == points->size());
    Vec3 centroid = Vec3::Zero();
    for (const auto& p : points->points) centroid += Vec3(p.x, p.y, p.z);
    centroid /= static_cast<double>(points->size());
    size_t same = 0;
    for (size_t i = 0; i < points->size(); ++i) {
      const Vec3 p((*points)[i].x, (*points)[i].y, (*points)[i].z);
      Vec3 n(normals[i].normal_x, normals[i].normal_y, normals[i].normal_z);
      if (n.dot(p - centroid) < 0) n = -n;
      same += n == cloud.normals[i] ? 1 : 0;
    }
    INFO(points->size() << " points");
    CHECK(same == points->size());
  }
}
