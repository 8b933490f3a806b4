// Shared by the tests of the shape formats: a scratch directory per test, sample shapes whose
// coordinates are not short decimals (so a lossy writer would be caught), and exact comparisons.
#pragma once
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include "ballast/shape/convex_polyhedron.h"
#include "ballast/shape/io/io_error.h"

namespace ballast::test {

class TempDir {
 public:
  TempDir() {
    static std::atomic<int> counter{0};
    path_ = std::filesystem::temp_directory_path() /
            ("ballast_io_test_" + std::to_string(::getpid()) + "_" + std::to_string(counter++) + "_" +
             std::to_string(std::random_device{}()));
    std::filesystem::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ignored;
    std::filesystem::remove_all(path_, ignored);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;

  std::string file(const std::string& name) const { return (path_ / name).string(); }
  // Writes `bytes` as the file `name` and returns its path.
  std::string write(const std::string& name, const std::string& bytes) const {
    std::ofstream(file(name), std::ios::binary) << bytes;
    return file(name);
  }
  // Everything in the directory, by file name.
  std::vector<std::string> listing() const {
    std::vector<std::string> names;
    for (const auto& entry : std::filesystem::directory_iterator(path_)) names.push_back(entry.path().filename().string());
    std::sort(names.begin(), names.end());
    return names;
  }

 private:
  std::filesystem::path path_;
};

inline std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// A cube of edge 0.1 at an offset with no short decimal form.
inline ConvexPolyhedron sample_cube() {
  const Vec3 o(0.1 / 3, -2.0 / 7, 1e-3 * M_PI);
  std::vector<Vec3> v;
  for (int i = 0; i < 8; ++i) v.push_back(o + Vec3(i & 1 ? 0.1 : 0, i & 2 ? 0.1 : 0, i & 4 ? 0.1 : 0));
  return ConvexPolyhedron::from_mesh(v, {{0, 4, 6, 2}, {1, 3, 7, 5}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 2, 3, 1}, {4, 5, 7, 6}});
}

// Hull of 40 random points in a 30 mm box: triangles, irregular doubles.
inline ConvexPolyhedron sample_random_hull(uint64_t seed = 20240611) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-0.015, 0.015);
  std::vector<Vec3> points;
  for (int i = 0; i < 40; ++i) {
    const double z = u(rng), y = u(rng), x = u(rng);  // one statement per draw: a call's arguments have no order
    points.emplace_back(x, y, z);
  }
  return ConvexPolyhedron::from_points(points);
}

// A box built from half-spaces: its vertices are computed intersections, not typed-in numbers.
inline ConvexPolyhedron sample_halfspace_box() {
  std::vector<Plane> planes;
  const Vec3 half(0.011, 0.017, 0.023), centre(0.3, -0.2, 0.1);
  for (int axis = 0; axis < 3; ++axis)
    for (double sign : {1.0, -1.0}) {
      Plane p;
      p.n = sign * Vec3::Unit(axis);
      p.d = sign * centre[axis] + half[axis];
      planes.push_back(p);
    }
  return ConvexPolyhedron::from_halfspaces(planes);
}

inline std::vector<ConvexPolyhedron> sample_shapes() { return {sample_cube(), sample_random_hull(), sample_halfspace_box()}; }

inline std::vector<Vec3> sorted_vertices(const ConvexPolyhedron& p) {
  std::vector<Vec3> v = p.vertices();
  std::sort(v.begin(), v.end(), [](const Vec3& a, const Vec3& b) {
    return std::lexicographical_compare(a.data(), a.data() + 3, b.data(), b.data() + 3);
  });
  return v;
}

// The same points, bit for bit (order aside), and the same face structure.
inline bool identical_geometry(const ConvexPolyhedron& a, const ConvexPolyhedron& b) {
  return sorted_vertices(a) == sorted_vertices(b) && a.num_faces() == b.num_faces() && a.num_edges() == b.num_edges();
}

// The message of the IoError that `run` throws, or a marker that none was thrown (any other exception
// escapes and fails the test, which is the point: readers report every bad file as an IoError).
template <class Run>
std::string io_error_of(Run&& run) {
  try {
    run();
  } catch (const io::IoError& e) {
    return e.what();
  }
  return "<no IoError thrown>";
}

}  // namespace ballast::test
