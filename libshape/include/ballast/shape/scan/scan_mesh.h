// The triangle mesh of a scan as it goes through the conversion pipeline (read, weld, repair,
// segment, fit), and the point cloud of a scan without faces. Lengths are in the file's unit until
// the converter scales them to metres (it says so in the field names where it matters).
#pragma once
#include <array>
#include <string>
#include <vector>

#include "ballast/shape/types.h"

namespace ballast::scan {

using Triangle = std::array<int, 3>;

struct TriangleMesh {
  std::vector<Vec3> vertices;
  std::vector<Triangle> triangles;  // counter-clockwise seen from outside once repaired
  // Per-vertex normals from the file (point clouds, or meshes that carry them); may be empty.
  std::vector<Vec3> normals;

  bool is_point_cloud() const { return triangles.empty(); }
  Vec3 triangle_normal_area2(int t) const {  // normal times twice the area (not normalised)
    const Triangle& f = triangles[t];
    return (vertices[f[1]] - vertices[f[0]]).cross(vertices[f[2]] - vertices[f[0]]);
  }
  Vec3 triangle_centroid(int t) const {
    const Triangle& f = triangles[t];
    return (vertices[f[0]] + vertices[f[1]] + vertices[f[2]]) / 3.0;
  }
  Aabb bounds() const {
    Aabb b;
    for (const Vec3& v : vertices) b.extend(v);
    return b;
  }
};

}  // namespace ballast::scan
