// Our PCD reader against PCL's, as an oracle: on every kind of file PCL writes (ascii, binary and
// binary_compressed; extra fields before and after x y z, fields with COUNT > 1, padding, organised
// clouds, NaN points) the points must agree bit for bit. PCL is linked into this test only.
#include <pcl/io/pcd_io.h>
#include <pcl/point_types.h>

#include <catch2/catch.hpp>
#include <cmath>
#include <filesystem>
#include <random>

#include "ballast/shape/scan/read_pcd.h"
#include "test_io_support.h"

using namespace ballast;
using namespace ballast::test;

namespace {

enum class Encoding { Ascii, Binary, Compressed };

template <class Point>
void write(const std::string& path, const pcl::PointCloud<Point>& cloud, Encoding encoding) {
  pcl::PCDWriter writer;
  const int rc = encoding == Encoding::Ascii    ? writer.writeASCII(path, cloud, 9)
                 : encoding == Encoding::Binary ? writer.writeBinary(path, cloud)
                                                : writer.writeBinaryCompressed(path, cloud);
  REQUIRE(rc == 0);
}

// PCL's points of `path`, the non-finite ones dropped as our reader drops them.
std::vector<Vec3> pcl_points(const std::string& path) {
  pcl::PointCloud<pcl::PointXYZ> cloud;
  REQUIRE(pcl::io::loadPCDFile(path, cloud) == 0);
  std::vector<Vec3> points;
  for (const auto& p : cloud.points)
    if (std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z)) points.emplace_back(p.x, p.y, p.z);
  return points;
}

void check_same(const std::string& path) {
  std::vector<std::string> warnings;
  const scan::TriangleMesh ours = scan::read_pcd(path, warnings);
  const std::vector<Vec3> theirs = pcl_points(path);
  REQUIRE(ours.vertices.size() == theirs.size());
  for (size_t i = 0; i < theirs.size(); ++i) {
    INFO(path << " point " << i);
    REQUIRE(ours.vertices[i] == theirs[i]);  // bit for bit: both are the file's float32 values
  }
}

template <class Point>
pcl::PointCloud<Point> random_cloud(unsigned seed, std::uint32_t width, std::uint32_t height, double nan_fraction) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  std::uniform_real_distribution<double> pick(0.0, 1.0);
  // Magnitudes across many decades, so that ascii text and float rounding are exercised.
  std::uniform_real_distribution<float> decade(-6.0f, 3.0f);
  pcl::PointCloud<Point> cloud(width, height);
  for (auto& p : cloud.points) {
    // One draw per statement: the operands of * have no order.
    const float mx = u(rng), ex = decade(rng), my = u(rng), ey = decade(rng);
    p.x = mx * std::pow(10.0f, ex);
    p.y = my * std::pow(10.0f, ey);
    p.z = u(rng);
    if (pick(rng) < nan_fraction) p.y = std::numeric_limits<float>::quiet_NaN();
  }
  cloud.is_dense = nan_fraction == 0.0;
  return cloud;
}

}  // namespace

TEST_CASE("pcd reader: the points agree bit for bit with PCL's on every encoding PCL writes", "[io][scan][pcd]") {
  TempDir dir;
  int files = 0;
  for (const Encoding encoding : {Encoding::Ascii, Encoding::Binary, Encoding::Compressed}) {
    const std::string tag = std::to_string(static_cast<int>(encoding));
    // x y z only; with NaN points; organised 7 x 5.
    const auto plain = random_cloud<pcl::PointXYZ>(1, 500, 1, 0.0);
    write(dir.file("plain" + tag + ".pcd"), plain, encoding);
    const auto holes = random_cloud<pcl::PointXYZ>(2, 300, 1, 0.1);
    write(dir.file("holes" + tag + ".pcd"), holes, encoding);
    const auto grid = random_cloud<pcl::PointXYZ>(3, 7, 5, 0.05);
    write(dir.file("grid" + tag + ".pcd"), grid, encoding);
    // x y z rgb normal_x normal_y normal_z curvature, with PCL's padding fields between them.
    auto rich = random_cloud<pcl::PointXYZRGBNormal>(4, 200, 1, 0.0);
    for (auto& p : rich.points) p.rgb = 1.5f, p.normal_x = 0.25f, p.curvature = 3.0f;
    write(dir.file("rich" + tag + ".pcd"), rich, encoding);
    // A descriptor-like field of COUNT 33 before x y z (PointWithViewpoint puts x y z first; a
    // PCLPointCloud2 of our own puts them last).
    pcl::PCLPointCloud2 blob;
    const auto base = random_cloud<pcl::PointXYZ>(5, 64, 1, 0.0);
    pcl::toPCLPointCloud2(base, blob);
    pcl::PCLPointCloud2 wide;
    wide.width = blob.width;
    wide.height = 1;
    wide.is_dense = true;
    pcl::PCLPointField hist;
    hist.name = "hist";
    hist.offset = 0;
    hist.datatype = pcl::PCLPointField::UINT16;
    hist.count = 33;
    wide.fields.push_back(hist);
    for (const char* axis : {"x", "y", "z"}) {
      pcl::PCLPointField f;
      f.name = axis;
      f.offset = static_cast<std::uint32_t>(66 + 4 * wide.fields.size() - 4);
      f.datatype = pcl::PCLPointField::FLOAT32;
      f.count = 1;
      wide.fields.push_back(f);
    }
    wide.point_step = 66 + 12;
    wide.row_step = wide.point_step * wide.width;
    wide.data.assign(wide.row_step, 0);
    for (std::uint32_t i = 0; i < wide.width; ++i) {
      for (int k = 0; k < 33; ++k) {
        const std::uint16_t h = static_cast<std::uint16_t>(i * 33 + k);
        std::memcpy(&wide.data[i * wide.point_step + 2 * k], &h, 2);
      }
      std::memcpy(&wide.data[i * wide.point_step + 66], &base.points[i].x, 12);
    }
    pcl::PCDWriter writer;
    const std::string wide_path = dir.file("wide" + tag + ".pcd");
    const int rc = encoding == Encoding::Ascii    ? writer.writeASCII(wide_path, wide, Eigen::Vector4f::Zero(),
                                                                      Eigen::Quaternionf::Identity(), 9)
                   : encoding == Encoding::Binary ? writer.writeBinary(wide_path, wide)
                                                  : writer.writeBinaryCompressed(wide_path, wide);
    REQUIRE(rc == 0);
    for (const char* name : {"plain", "holes", "grid", "rich", "wide"}) {
      check_same(dir.file(name + tag + ".pcd"));
      ++files;
    }
  }
  CHECK(files == 15);
}

TEST_CASE("pcd reader: NaN points are skipped with one warning, a cloud of only NaN is refused", "[io][scan][pcd]") {
  TempDir dir;
  auto cloud = random_cloud<pcl::PointXYZ>(6, 40, 1, 0.0);
  for (int i = 0; i < 10; ++i) cloud.points[3 * i].z = std::numeric_limits<float>::quiet_NaN();
  cloud.is_dense = false;
  write(dir.file("some.pcd"), cloud, Encoding::Compressed);
  std::vector<std::string> warnings;
  CHECK(scan::read_pcd(dir.file("some.pcd"), warnings).vertices.size() == 30);
  REQUIRE(warnings.size() == 1);
  CHECK_THAT(warnings[0], Catch::Matchers::Contains("10 points"));
  for (auto& p : cloud.points) p.x = std::numeric_limits<float>::quiet_NaN();
  write(dir.file("none.pcd"), cloud, Encoding::Binary);
  CHECK_THAT(io_error_of([&] { scan::read_pcd(dir.file("none.pcd"), warnings); }),
             Catch::Matchers::Contains("none.pcd") && Catch::Matchers::Contains("no finite points"));
}
