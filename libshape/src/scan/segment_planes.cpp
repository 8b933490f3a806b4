#include "ballast/shape/scan/segment_planes.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <numeric>
#include <unordered_map>

namespace ballast::scan {

Plane PlaneMoments::fit(double* rms_out) const {
  const Vec3 m = mean();
  const Mat3 cov = second / weight - m * m.transpose();
  Eigen::SelfAdjointEigenSolver<Mat3> eig(cov);
  Vec3 n = eig.eigenvectors().col(0);
  if (n.dot(normal_sum) < 0) n = -n;
  if (rms_out) *rms_out = std::sqrt(std::max(0.0, eig.eigenvalues()(0)));
  return {n, n.dot(m)};
}

namespace {

struct Grid {
  Vec3 origin;
  double cell;
  int nx, ny, nz;
  int index(const Vec3& p) const {
    const Vec3 q = (p - origin) / cell;
    const int i = std::clamp(static_cast<int>(q.x()), 0, nx - 1), j = std::clamp(static_cast<int>(q.y()), 0, ny - 1),
              k = std::clamp(static_cast<int>(q.z()), 0, nz - 1);
    return (k * ny + j) * nx + i;
  }
};

}  // namespace

Segmentation segment_planes(const TriangleMesh& mesh, const SegmentParams& params) {
  Segmentation seg;
  const bool cloud = mesh.is_point_cloud();
  const Aabb box = mesh.bounds();
  const size_t samples = cloud ? mesh.vertices.size() : mesh.triangles.size();
  // Mesh resolution: the rms triangle edge (or point spacing) estimated from the area per sample.
  double area = 0;
  if (!cloud)
    for (size_t t = 0; t < samples; ++t) area += 0.5 * mesh.triangle_normal_area2(static_cast<int>(t)).norm();
  else
    area = 4 * M_PI * params.r_eq * params.r_eq * 1.2;  // surface of a rock of that r_eq, roughly
  const double spacing = std::sqrt(2.0 * area / std::max<size_t>(1, samples)) * (cloud ? 0.7 : 1.0);
  seg.cell = params.cell > 0 ? params.cell : std::max({0.05 * params.r_eq, 1.5 * spacing, box.diagonal() / 120.0});
  Grid grid{box.lo - Vec3::Constant(1e-9 * box.diagonal()), seg.cell, 0, 0, 0};
  const Vec3 extent = box.size() / seg.cell;
  grid.nx = static_cast<int>(extent.x()) + 1;
  grid.ny = static_cast<int>(extent.y()) + 1;
  grid.nz = static_cast<int>(extent.z()) + 1;

  // One pass: samples into sparse cells.
  std::unordered_map<int, int> cell_of_index;
  std::vector<PlaneMoments> cells;
  std::vector<int> cell_grid;  // grid index of each cell
  seg.sample_cell.resize(samples);
  for (size_t s = 0; s < samples; ++s) {
    PlaneMoments m;
    Vec3 c;
    if (!cloud) {
      const Triangle& f = mesh.triangles[s];
      const Vec3 &a = mesh.vertices[f[0]], &b = mesh.vertices[f[1]], &d = mesh.vertices[f[2]];
      const Vec3 n2 = (b - a).cross(d - a);
      const double w = 0.5 * n2.norm();
      c = (a + b + d) / 3.0;
      m.weight = w;
      m.sum = w * c;
      // Exact second moment of the triangle: A/12 (sum v v^T + (sum v)(sum v)^T).
      const Vec3 sv = a + b + d;
      m.second = w / 12.0 * (a * a.transpose() + b * b.transpose() + d * d.transpose() + sv * sv.transpose());
      m.normal_sum = 0.5 * n2;
    } else {
      c = mesh.vertices[s];
      m.weight = 1;
      m.sum = c;
      m.second = c * c.transpose();
      m.normal_sum = mesh.normals.empty() ? Vec3::Zero() : mesh.normals[s];
    }
    const int g = grid.index(c);
    auto [it, inserted] = cell_of_index.emplace(g, static_cast<int>(cells.size()));
    if (inserted) {
      cells.emplace_back();
      cell_grid.push_back(g);
    }
    cells[it->second].add(m);
    seg.sample_cell[s] = it->second;
  }
  const int nc = static_cast<int>(cells.size());
  for (const auto& c : cells) seg.total_weight += c.weight;

  // Per cell: mean normal and its length ratio (1 = flat and consistent; smaller at edges and corners).
  std::vector<Vec3> normal(nc);
  std::vector<double> flatness(nc);
  for (int i = 0; i < nc; ++i) {
    const double len = cells[i].normal_sum.norm();
    normal[i] = len > 0 ? Vec3(cells[i].normal_sum / len) : Vec3::UnitZ();
    flatness[i] = cloud ? len / cells[i].weight : len / cells[i].weight;
  }
  // Neighbours (26) of each cell among the occupied ones.
  auto neighbours = [&](int i, std::vector<int>& out) {
    out.clear();
    const int g = cell_grid[i];
    const int x = g % grid.nx, y = (g / grid.nx) % grid.ny, z = g / (grid.nx * grid.ny);
    for (int dz = -1; dz <= 1; ++dz)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          if (!dx && !dy && !dz) continue;
          const int X = x + dx, Y = y + dy, Z = z + dz;
          if (X < 0 || Y < 0 || Z < 0 || X >= grid.nx || Y >= grid.ny || Z >= grid.nz) continue;
          auto it = cell_of_index.find((Z * grid.ny + Y) * grid.nx + X);
          if (it != cell_of_index.end()) out.push_back(it->second);
        }
  };
  // Seed order and noise estimate from the neighbourhood of each cell: the flatness of the summed
  // normals, and the plane rms of the neighbourhood's samples.
  std::vector<double> seed_score(nc), local_rms(nc);
  std::vector<int> nb;
  for (int i = 0; i < nc; ++i) {
    neighbours(i, nb);
    PlaneMoments m = cells[i];
    for (int j : nb) m.add(cells[j]);
    seed_score[i] = m.normal_sum.norm() / m.weight;
    double rms = 0;
    if (m.weight > 0) m.fit(&rms);
    local_rms[i] = rms;
  }
  {
    // The noise is the rms of the flattest quarter of neighbourhoods (faces, not edges).
    std::vector<int> order(nc);
    std::iota(order.begin(), order.end(), 0);
    std::sort(order.begin(), order.end(), [&](int a, int b) { return seed_score[a] > seed_score[b]; });
    std::vector<double> r;
    for (int k = 0; k < std::max(1, nc / 4); ++k) r.push_back(local_rms[order[k]]);
    std::nth_element(r.begin(), r.begin() + r.size() / 2, r.end());
    seg.noise = r[r.size() / 2];
  }
  seg.distance = params.distance > 0 ? params.distance : std::max(3.0 * seg.noise, 0.01 * params.r_eq);

  std::vector<int> order(nc);
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return seed_score[a] > seed_score[b]; });
  seg.cell_region.assign(nc, -1);
  const double cos_angle = std::cos(params.angle_deg * M_PI / 180.0);
  std::vector<int> frontier;
  for (int seed : order) {
    if (seg.cell_region[seed] >= 0) continue;
    Region region;
    const int id = static_cast<int>(seg.regions.size());
    region.moments = cells[seed];
    // The seed's plane: its neighbourhood's least-squares plane (one cell may hold too few samples).
    neighbours(seed, nb);
    {
      PlaneMoments m = cells[seed];
      for (int j : nb) m.add(cells[j]);
      region.plane = m.fit();
    }
    if (region.plane.n.dot(normal[seed]) < cos_angle) continue;  // not flat enough to seed
    seg.cell_region[seed] = id;
    region.cells.push_back(seed);
    frontier.assign(1, seed);
    double refit_at = 2 * region.moments.weight;
    while (!frontier.empty()) {
      const int c = frontier.back();
      frontier.pop_back();
      neighbours(c, nb);
      for (int j : nb) {
        if (seg.cell_region[j] >= 0) continue;
        if (normal[j].dot(region.plane.n) < cos_angle) continue;
        if (std::abs(region.plane.signed_distance(cells[j].mean())) > seg.distance) continue;
        seg.cell_region[j] = id;
        region.cells.push_back(j);
        region.moments.add(cells[j]);
        frontier.push_back(j);
        if (region.moments.weight > refit_at && region.cells.size() >= 6) {
          region.plane = region.moments.fit();
          refit_at = 1.5 * region.moments.weight;
        }
      }
    }
    if (region.cells.size() >= 3) region.plane = region.moments.fit(&region.rms);
    seg.regions.push_back(std::move(region));
  }
  // Drop the small regions (edges, corners, noise), releasing their cells.
  std::vector<Region> kept;
  for (auto& r : seg.regions) {
    if (r.moments.weight >= params.min_region_fraction * seg.total_weight && r.cells.size() >= 3) kept.push_back(std::move(r));
  }
  seg.regions = std::move(kept);
  seg.cell_neighbour_start.assign(1, 0);
  for (int i = 0; i < nc; ++i) {
    neighbours(i, nb);
    seg.cell_neighbours.insert(seg.cell_neighbours.end(), nb.begin(), nb.end());
    seg.cell_neighbour_start.push_back(static_cast<int>(seg.cell_neighbours.size()));
  }
  seg.cells = std::move(cells);
  seg.cell_normal = std::move(normal);
  std::fill(seg.cell_region.begin(), seg.cell_region.end(), -1);
  for (size_t r = 0; r < seg.regions.size(); ++r)
    for (int c : seg.regions[r].cells) seg.cell_region[c] = static_cast<int>(r);
  return seg;
}

}  // namespace ballast::scan
