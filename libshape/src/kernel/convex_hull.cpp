// ConvexPolyhedron::from_points: CGAL's convex hull with exact predicates (the only CGAL translation
// unit of the kernel: it is slow to compile). Hull vertices are input points, never rounded.
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/convex_hull_3.h>

#include <algorithm>

#include "ballast/shape/convex_polyhedron.h"

namespace ballast {

ConvexPolyhedron ConvexPolyhedron::from_points(std::span<const Vec3> points) {
  using K = CGAL::Exact_predicates_inexact_constructions_kernel;
  using P = K::Point_3;
  if (points.size() < 4)
    throw GeometryError("a convex hull needs at least 4 points, got " + std::to_string(points.size()));
  std::vector<P> pts;
  pts.reserve(points.size());
  for (size_t i = 0; i < points.size(); ++i) {
    if (!points[i].allFinite()) throw GeometryError("point " + std::to_string(i) + " has a NaN or infinite coordinate");
    pts.emplace_back(points[i].x(), points[i].y(), points[i].z());
  }
  // Exact tests for the degenerate inputs convex_hull_3 would turn into a flat or empty "hull".
  size_t i1 = 1;
  while (i1 < pts.size() && pts[i1] == pts[0]) ++i1;
  if (i1 == pts.size()) throw GeometryError("all points coincide");
  size_t i2 = i1 + 1;
  while (i2 < pts.size() && CGAL::collinear(pts[0], pts[i1], pts[i2])) ++i2;
  if (i2 == pts.size()) throw GeometryError("all points are collinear: the hull has no volume");
  size_t i3 = i2 + 1;
  while (i3 < pts.size() && CGAL::coplanar(pts[0], pts[i1], pts[i2], pts[i3])) ++i3;
  if (i3 == pts.size()) throw GeometryError("all points are coplanar: the hull has no volume");

  CGAL::Surface_mesh<P> mesh;
  CGAL::convex_hull_3(pts.begin(), pts.end(), mesh);
  std::vector<Vec3> vertices;
  std::vector<int> index(mesh.number_of_vertices() + mesh.number_of_removed_vertices(), -1);
  for (auto v : mesh.vertices()) {
    index[v.idx()] = static_cast<int>(vertices.size());
    const P& p = mesh.point(v);
    vertices.emplace_back(p.x(), p.y(), p.z());
  }
  std::vector<std::vector<int>> faces;
  for (auto f : mesh.faces()) {
    std::vector<int> loop;
    for (auto v : CGAL::vertices_around_face(mesh.halfedge(f), mesh)) loop.push_back(index[v.idx()]);
    faces.push_back(std::move(loop));
  }
  // CGAL's output order varies between calls in one process (its internal state carries over), so
  // the result is put in a canonical order: vertices sorted lexicographically, each face loop
  // starting at its smallest vertex, faces sorted. The same points then give the same polyhedron
  // bit for bit, which a DEM run needs to be reproducible.
  std::vector<int> order(vertices.size());
  for (size_t i = 0; i < order.size(); ++i) order[i] = static_cast<int>(i);
  std::sort(order.begin(), order.end(), [&](int a, int b) {
    return std::lexicographical_compare(vertices[a].data(), vertices[a].data() + 3, vertices[b].data(), vertices[b].data() + 3);
  });
  std::vector<int> rank(vertices.size());
  std::vector<Vec3> sorted(vertices.size());
  for (size_t i = 0; i < order.size(); ++i) {
    rank[order[i]] = static_cast<int>(i);
    sorted[i] = vertices[order[i]];
  }
  for (auto& loop : faces) {
    for (int& v : loop) v = rank[v];
    std::rotate(loop.begin(), std::min_element(loop.begin(), loop.end()), loop.end());
  }
  std::sort(faces.begin(), faces.end());
  return from_mesh(std::move(sorted), faces);  // merges coplanar hull triangles into polygons
}

}  // namespace ballast
