#include "ballast/shape/scan/repair_mesh.h"

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <numeric>
#include <unordered_map>

namespace ballast::scan {
namespace {

struct PositionKey {
  uint64_t x, y, z;
  bool operator==(const PositionKey& o) const { return x == o.x && y == o.y && z == o.z; }
};
struct PositionHash {
  size_t operator()(const PositionKey& k) const {
    uint64_t h = k.x * 0x9E3779B97F4A7C15ull;
    h ^= (k.y + 0x7F4A7C159E3779B9ull) * 0xBF58476D1CE4E5B9ull;
    h ^= (k.z + 0x94D049BB133111EBull) * 0x94D049BB133111EBull;
    return static_cast<size_t>(h ^ (h >> 31));
  }
};
uint64_t bits(double v) {
  if (v == 0.0) v = 0.0;  // -0 and +0 weld
  uint64_t b;
  std::memcpy(&b, &v, 8);
  return b;
}

// Edge key of an undirected edge.
uint64_t edge_key(int a, int b) {
  const uint32_t lo = static_cast<uint32_t>(std::min(a, b)), hi = static_cast<uint32_t>(std::max(a, b));
  return (static_cast<uint64_t>(lo) << 32) | hi;
}

struct HalfEdge {
  uint64_t key;
  int triangle;
  int8_t corner;  // edge from corner to corner + 1
};

int find_root(std::vector<int>& parent, int i) {
  while (parent[i] != i) i = parent[i] = parent[parent[i]];
  return i;
}

}  // namespace

int weld_by_position(TriangleMesh& mesh) {
  std::unordered_map<PositionKey, int, PositionHash> index;
  index.reserve(mesh.vertices.size());
  std::vector<int> remap(mesh.vertices.size());
  std::vector<Vec3> welded;
  std::vector<Vec3> normals;
  const bool has_normals = mesh.normals.size() == mesh.vertices.size();
  welded.reserve(mesh.vertices.size() / 2 + 1);
  for (size_t i = 0; i < mesh.vertices.size(); ++i) {
    const Vec3& v = mesh.vertices[i];
    auto [it, inserted] = index.emplace(PositionKey{bits(v.x()), bits(v.y()), bits(v.z())}, static_cast<int>(welded.size()));
    if (inserted) {
      welded.push_back(v);
      if (has_normals) normals.push_back(mesh.normals[i]);
    }
    remap[i] = it->second;
  }
  for (Triangle& t : mesh.triangles)
    for (int& i : t) i = remap[i];
  const int merged = static_cast<int>(mesh.vertices.size() - welded.size());
  mesh.vertices = std::move(welded);
  mesh.normals = std::move(normals);
  return merged;
}

MeshReport repair_and_orient(TriangleMesh& mesh) {
  MeshReport r;
  r.input_triangles = static_cast<int>(mesh.triangles.size());
  // Degenerate triangles: a repeated vertex, or no area (collinear). The area test is relative to the
  // squared longest edge so that it does not depend on the unit.
  std::vector<Triangle> kept;
  kept.reserve(mesh.triangles.size());
  for (size_t t = 0; t < mesh.triangles.size(); ++t) {
    const Triangle& f = mesh.triangles[t];
    if (f[0] == f[1] || f[1] == f[2] || f[0] == f[2]) {
      ++r.degenerate_removed;
      continue;
    }
    const Vec3 e0 = mesh.vertices[f[1]] - mesh.vertices[f[0]], e1 = mesh.vertices[f[2]] - mesh.vertices[f[0]];
    const double longest = std::max({e0.squaredNorm(), e1.squaredNorm(), (e1 - e0).squaredNorm()});
    if (!(e0.cross(e1).norm() > 1e-12 * longest)) {
      ++r.degenerate_removed;
      continue;
    }
    kept.push_back(f);
  }
  // Duplicates: the same vertex set, whatever the order or orientation.
  {
    std::vector<std::pair<std::array<int, 3>, int>> sorted(kept.size());
    for (size_t t = 0; t < kept.size(); ++t) {
      std::array<int, 3> s = kept[t];
      std::sort(s.begin(), s.end());
      sorted[t] = {s, static_cast<int>(t)};
    }
    std::sort(sorted.begin(), sorted.end());
    std::vector<char> duplicate(kept.size(), 0);
    for (size_t i = 1; i < sorted.size(); ++i)
      if (sorted[i].first == sorted[i - 1].first) duplicate[sorted[i].second] = 1;
    std::vector<Triangle> unique;
    unique.reserve(kept.size());
    for (size_t t = 0; t < kept.size(); ++t) {
      if (duplicate[t]) ++r.duplicates_removed;
      else unique.push_back(kept[t]);
    }
    kept = std::move(unique);
  }
  mesh.triangles = std::move(kept);
  if (mesh.triangles.empty()) throw GeometryError("no usable triangles (all degenerate or duplicate)");

  // Unused vertices go.
  {
    std::vector<int> remap(mesh.vertices.size(), -1);
    std::vector<Vec3> used;
    std::vector<Vec3> normals;
    const bool has_normals = mesh.normals.size() == mesh.vertices.size();
    for (Triangle& t : mesh.triangles)
      for (int& i : t) {
        if (remap[i] < 0) {
          remap[i] = static_cast<int>(used.size());
          used.push_back(mesh.vertices[i]);
          if (has_normals) normals.push_back(mesh.normals[i]);
        }
        i = remap[i];
      }
    mesh.vertices = std::move(used);
    mesh.normals = std::move(normals);
  }
  const int nt = static_cast<int>(mesh.triangles.size());
  r.triangles = nt;
  r.vertices = static_cast<int>(mesh.vertices.size());

  // Edge table: half-edges sorted by undirected key.
  std::vector<HalfEdge> half(3 * static_cast<size_t>(nt));
  for (int t = 0; t < nt; ++t)
    for (int c = 0; c < 3; ++c)
      half[3 * t + c] = {edge_key(mesh.triangles[t][c], mesh.triangles[t][(c + 1) % 3]), t, static_cast<int8_t>(c)};
  std::sort(half.begin(), half.end(), [](const HalfEdge& a, const HalfEdge& b) {
    return a.key != b.key ? a.key < b.key : a.triangle < b.triangle;
  });
  // Manifold adjacency: neighbour[3t + c] across edge c, or -1.
  std::vector<int> neighbour(3 * static_cast<size_t>(nt), -1);
  std::vector<int> parent_boundary;  // union-find over vertices of boundary edges, to count loops
  std::vector<uint64_t> boundary;
  for (size_t i = 0; i < half.size();) {
    size_t j = i;
    while (j < half.size() && half[j].key == half[i].key) ++j;
    const size_t count = j - i;
    if (count == 1) boundary.push_back(half[i].key);
    else if (count == 2) {
      neighbour[3 * half[i].triangle + half[i].corner] = half[i + 1].triangle;
      neighbour[3 * half[i + 1].triangle + half[i + 1].corner] = half[i].triangle;
    } else {
      ++r.nonmanifold_edges;
    }
    i = j;
  }
  r.boundary_edges = static_cast<int>(boundary.size());
  if (!boundary.empty()) {
    std::unordered_map<int, int> id;
    std::vector<int> parent;
    auto node = [&](int v) {
      auto [it, inserted] = id.emplace(v, static_cast<int>(parent.size()));
      if (inserted) parent.push_back(it->second);
      return it->second;
    };
    for (uint64_t k : boundary) {
      const int a = find_root(parent, node(static_cast<int>(k >> 32)));
      const int b = find_root(parent, node(static_cast<int>(k & 0xffffffffu)));
      if (a != b) parent[a] = b;
    }
    for (size_t i = 0; i < parent.size(); ++i)
      if (find_root(parent, static_cast<int>(i)) == static_cast<int>(i)) ++r.holes;
  }

  // Orientation: breadth-first over manifold edges; a neighbour that runs the shared edge in the same
  // direction is flipped. Then each piece is turned outward (positive enclosed volume about its centroid).
  std::vector<int> component(nt, -1);
  std::vector<int> queue;
  queue.reserve(nt);
  auto runs = [&](int t, int a, int b) {  // whether triangle t has the directed edge a -> b
    const Triangle& f = mesh.triangles[t];
    for (int c = 0; c < 3; ++c)
      if (f[c] == a && f[(c + 1) % 3] == b) return true;
    return false;
  };
  int flipped_bfs = 0;
  for (int seed = 0; seed < nt; ++seed) {
    if (component[seed] >= 0) continue;
    const int comp = r.components++;
    const size_t first = queue.size();
    component[seed] = comp;
    queue.push_back(seed);
    for (size_t q = first; q < queue.size(); ++q) {
      const int t = queue[q];
      for (int c = 0; c < 3; ++c) {
        const int u = neighbour[3 * t + c];
        if (u < 0 || component[u] >= 0) continue;
        const int a = mesh.triangles[t][c], b = mesh.triangles[t][(c + 1) % 3];
        component[u] = comp;
        if (runs(u, a, b)) {  // same direction: inconsistent, flip u (its neighbour slots follow)
          std::swap(mesh.triangles[u][1], mesh.triangles[u][2]);
          // Corner c of the flipped triangle: edge (0,1) <-> (2,0), (1,2) stays as (2,1) reversed.
          std::swap(neighbour[3 * u + 0], neighbour[3 * u + 2]);
          ++flipped_bfs;
        }
        queue.push_back(u);
      }
    }
    // Outward: the signed volume of the piece about its vertex centroid.
    Vec3 c = Vec3::Zero();
    for (size_t q = first; q < queue.size(); ++q) c += mesh.triangle_centroid(queue[q]);
    c /= static_cast<double>(queue.size() - first);
    double volume = 0;
    for (size_t q = first; q < queue.size(); ++q) {
      const Triangle& f = mesh.triangles[queue[q]];
      volume += (mesh.vertices[f[0]] - c).dot((mesh.vertices[f[1]] - c).cross(mesh.vertices[f[2]] - c)) / 6.0;
    }
    if (volume < 0) {
      for (size_t q = first; q < queue.size(); ++q) {
        const int t = queue[q];
        std::swap(mesh.triangles[t][1], mesh.triangles[t][2]);
        std::swap(neighbour[3 * t + 0], neighbour[3 * t + 2]);
      }
    }
  }
  // Flips counted against the file's own winding: how many triangles now differ from it is what a user
  // wants to know ("flipped normals"); approximate it by the BFS flips, or their complement when the
  // whole piece was then turned around.
  r.flipped = std::min(flipped_bfs, nt - flipped_bfs);
  r.closed = r.boundary_edges == 0 && r.nonmanifold_edges == 0;
  const Vec3 origin = mesh.vertices[0];
  double volume = 0;
  for (const Triangle& f : mesh.triangles)
    volume += (mesh.vertices[f[0]] - origin).dot((mesh.vertices[f[1]] - origin).cross(mesh.vertices[f[2]] - origin)) / 6.0;
  r.signed_volume = volume;
  return r;
}

}  // namespace ballast::scan
