#include "ballast/shape/scan/synthetic_scan.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <unordered_map>

#include "ballast/shape/io/atomic_file.h"
#include "ballast/shape/shape_stats/sieve_size.h"

namespace ballast::scan {

const char* to_string(ScanForm form) {
  switch (form) {
    case ScanForm::Equant: return "equant";
    case ScanForm::Flat: return "flat";
    case ScanForm::Elongated: return "elongated";
  }
  return "?";
}

namespace {

// Geodesic sphere of frequency n: every icosahedron face split into n^2 triangles, 20 n^2 in all.
// Points shared by two or more faces are keyed by their integer barycentric weights on the
// icosahedron's vertices, so they are computed once and the mesh is closed and manifold.
TriangleMesh geodesic_sphere(int n) {
  const double p = (1.0 + std::sqrt(5.0)) / 2.0;
  const Vec3 ico[12] = {{-1, p, 0}, {1, p, 0}, {-1, -p, 0}, {1, -p, 0}, {0, -1, p}, {0, 1, p},
                        {0, -1, -p}, {0, 1, -p}, {p, 0, -1}, {p, 0, 1}, {-p, 0, -1}, {-p, 0, 1}};
  const int tri[20][3] = {{0, 11, 5}, {0, 5, 1},  {0, 1, 7},   {0, 7, 10}, {0, 10, 11}, {1, 5, 9}, {5, 11, 4},
                          {11, 10, 2}, {10, 7, 6}, {7, 1, 8},  {3, 9, 4},  {3, 4, 2},   {3, 2, 6}, {3, 6, 8},
                          {3, 8, 9},  {4, 9, 5},  {2, 4, 11}, {6, 2, 10}, {8, 6, 7},   {9, 8, 1}};
  TriangleMesh mesh;
  std::unordered_map<uint64_t, int> index;
  auto vertex = [&](int a, int wa, int b, int wb, int c, int wc) {
    // Only the non-zero weights, in vertex order, make the key (and the sum, so that it is bit-identical).
    std::pair<int, int> w[3] = {{wa ? a : 99, wa}, {wb ? b : 99, wb}, {wc ? c : 99, wc}};
    std::sort(std::begin(w), std::end(w));
    uint64_t key = 0;
    Vec3 x = Vec3::Zero();
    for (const auto& [v, weight] : w) {
      if (weight == 0) continue;
      key = (key << 21) | static_cast<uint64_t>(v) << 16 | static_cast<uint64_t>(weight);
      x += weight * ico[v];
    }
    auto [it, inserted] = index.emplace(key, static_cast<int>(mesh.vertices.size()));
    if (inserted) mesh.vertices.push_back(x.normalized());
    return it->second;
  };
  for (const auto& t : tri) {
    // Row i from corner t[0]; (i, j) = weights on t[1] and t[2].
    auto at = [&](int i, int j) { return vertex(t[0], n - i, t[1], i - j, t[2], j); };
    for (int i = 0; i < n; ++i)
      for (int j = 0; j <= i; ++j) {
        mesh.triangles.push_back({at(i, j), at(i + 1, j), at(i + 1, j + 1)});
        if (j < i) mesh.triangles.push_back({at(i, j), at(i + 1, j + 1), at(i, j + 1)});
      }
  }
  return mesh;
}

Vec3 semi_axes_for(Rng& rng, ScanForm form) {
  Vec3 base = form == ScanForm::Flat ? Vec3(1, 1, 0.45) : form == ScanForm::Elongated ? Vec3(2.2, 1, 1) : Vec3(1, 1, 1);
  const double spread = form == ScanForm::Equant ? 0.15 : 0.10;
  for (int i = 0; i < 3; ++i) base(i) *= 1.0 + spread * (2.0 * uniform01(rng) - 1.0);
  return base;
}

// Distance from c along the unit direction u to the boundary of the polyhedron (c inside).
double ray_exit(const ConvexPolyhedron& p, const Vec3& c, const Vec3& u) {
  double t = std::numeric_limits<double>::infinity();
  for (const Plane& pl : p.planes()) {
    const double nu = pl.n.dot(u);
    if (nu > 1e-12) t = std::min(t, (pl.d - pl.n.dot(c)) / nu);
  }
  return t;
}

template <class T>
void put(std::ostream& out, T value) {
  char bytes[sizeof(T)];
  std::memcpy(bytes, &value, sizeof(T));  // little-endian hosts only (x86-64, aarch64)
  out.write(bytes, sizeof(T));
}

// The scan of `local` (any size; the drawing frame or the principal frame, its long axes stretched by
// `semi`): a uniform random rotation and an offset of a few r_eq, the projected geodesic sphere,
// snapping, holes, noise.
SyntheticScan scan_local(Rng& rng, const ConvexPolyhedron& local, const Vec3& semi, const SyntheticScanSpec& spec);

}  // namespace

double smallest_crease_deg(const ConvexPolyhedron& p) {
  double max_cos = -1;
  for (int f = 0; f < p.num_faces(); ++f)
    for (int k = p.face_start()[f]; k < p.face_start()[f + 1]; ++k)
      max_cos = std::max(max_cos, p.planes()[f].n.dot(p.planes()[p.face_neighbours()[k]].n));
  return std::acos(std::clamp(max_cos, -1.0, 1.0)) * 180.0 / M_PI;
}

SyntheticScan make_synthetic_scan(Rng& rng, const SyntheticScanSpec& spec) {
  if (spec.faces < 4) throw GeometryError("synthetic scan: at least 4 faces, asked for " + std::to_string(spec.faces));
  if (spec.triangles < 80) throw GeometryError("synthetic scan: at least 80 triangles, asked for " + std::to_string(spec.triangles));
  if (!(spec.r_eq_m > 0) || !(spec.noise_rel >= 0)) throw GeometryError("synthetic scan: r_eq must be > 0 and noise >= 0");
  if (spec.holes < 0 || spec.holes > kMaxSyntheticHoles)
    throw GeometryError("synthetic scan: 0 to " + std::to_string(kMaxSyntheticHoles) + " holes, asked for " +
                        std::to_string(spec.holes));
  if (!(spec.min_crease_deg >= 0 && spec.min_crease_deg <= kMaxSyntheticCreaseDeg))
    throw GeometryError("synthetic scan: a minimum crease from 0 to 45 degrees, asked for " +
                        std::to_string(spec.min_crease_deg));
  const Vec3 semi = semi_axes_for(rng, spec.form);
  ConvexPolyhedron local;
  for (int attempt = 0;; ++attempt) {
    local = random_tangent_polyhedron(rng, spec.faces, semi);
    if (smallest_crease_deg(local) >= spec.min_crease_deg) break;
    if (attempt > 5000) throw GeometryError("synthetic scan: no polyhedron with " + std::to_string(spec.faces) + " faces and creases >= " + std::to_string(spec.min_crease_deg) + " degrees");
  }
  const double scale = spec.r_eq_m / local.r_eq();
  return scan_local(rng, local.scaled(Vec3::Constant(scale)), semi, spec);
}

SyntheticScan make_synthetic_scan_of(Rng& rng, const ConvexPolyhedron& rock, const SyntheticScanSpec& spec_in) {
  if (spec_in.triangles < 80)
    throw GeometryError("synthetic scan: at least 80 triangles, asked for " + std::to_string(spec_in.triangles));
  if (!(spec_in.noise_rel >= 0)) throw GeometryError("synthetic scan: noise must be >= 0");
  SyntheticScanSpec spec = spec_in;
  spec.faces = rock.num_faces();
  spec.r_eq_m = rock.r_eq();
  // The principal frame gives the semi-axes that spread the mesh's triangles evenly over long rocks.
  const ConvexPolyhedron local = rock.in_principal_frame();
  const Aabb& b = local.bounds();
  const Vec3 semi = 0.5 * (b.hi - b.lo) / (0.5 * (b.hi - b.lo)).maxCoeff();
  return scan_local(rng, local, semi, spec);
}

namespace {

SyntheticScan scan_local(Rng& rng, const ConvexPolyhedron& local, const Vec3& semi, const SyntheticScanSpec& spec) {
  SyntheticScan out;
  out.spec = spec;
  const Mat3 rotation = random_rotation(rng).toRotationMatrix();
  const Vec3 offset = spec.r_eq_m * (4 * uniform01_vec3(rng) - Vec3::Constant(2));

  // Scanner-like triangulation: directions of a geodesic sphere stretched by the semi-axes (so the
  // triangles are of similar size on flat and elongated rocks), projected from the centroid.
  const int n = std::max(2, static_cast<int>(std::lround(std::sqrt(spec.triangles / 20.0))));
  TriangleMesh mesh = geodesic_sphere(n);
  const Vec3 c = local.centroid();
  for (Vec3& v : mesh.vertices) {
    const Vec3 u = v.cwiseProduct(semi).normalized();
    v = c + ray_exit(local, c, u) * u;
  }

  // Feature snapping, as a scanner's mesher does with dense samples: vertices within a third of the
  // mean edge length of a true edge move onto it, and the nearest vertex of each true corner onto the
  // corner, so that triangles do not cut the edges into chamfers wider than the noise.
  {
    double edge_sum = 0;
    for (const Triangle& t : mesh.triangles) edge_sum += (mesh.vertices[t[0]] - mesh.vertices[t[1]]).norm();
    const double snap = edge_sum / mesh.triangles.size() / 3.0;
    std::vector<std::pair<int, int>> edges;
    for (int f = 0; f < local.num_faces(); ++f) {
      const auto face = local.face(f);
      for (size_t i = 0; i < face.size(); ++i) {
        const int a = face[i], b = face[(i + 1) % face.size()];
        if (a < b) edges.emplace_back(a, b);
      }
    }
    const auto& pv = local.vertices();
    for (Vec3& v : mesh.vertices) {
      double best = snap;
      Vec3 target = v;
      for (const auto& [a, b] : edges) {
        const Vec3 ab = pv[b] - pv[a];
        const double t = std::clamp((v - pv[a]).dot(ab) / ab.squaredNorm(), 0.0, 1.0);
        const Vec3 q = pv[a] + t * ab;
        const double d = (q - v).norm();
        if (d < best) {
          best = d;
          target = q;
        }
      }
      v = target;
    }
    // Each corner takes its nearest vertex not already taken by another corner (sharp corners can be
    // more than an edge length from any vertex of the projected sphere).
    std::vector<char> taken(mesh.vertices.size(), 0);
    for (const Vec3& corner : pv) {
      size_t nearest = 0;
      double best = std::numeric_limits<double>::infinity();
      for (size_t i = 0; i < mesh.vertices.size(); ++i) {
        const double d = (mesh.vertices[i] - corner).squaredNorm();
        if (d < best && !taken[i]) {
          best = d;
          nearest = i;
        }
      }
      mesh.vertices[nearest] = corner;
      taken[nearest] = 1;
    }
  }

  // Holes: drop the triangles within a disc of about 0.5 % of the surface around random vertices.
  if (spec.holes > 0) {
    const double radius = std::sqrt(0.005 * local.surface_area() / M_PI);
    std::vector<char> drop(mesh.triangles.size(), 0);
    for (int h = 0; h < spec.holes; ++h) {
      const Vec3 centre = mesh.vertices[static_cast<size_t>(uniform01(rng) * mesh.vertices.size())];
      for (size_t t = 0; t < mesh.triangles.size(); ++t)
        if ((mesh.triangle_centroid(static_cast<int>(t)) - centre).norm() < radius) drop[t] = 1;
    }
    std::vector<Triangle> kept;
    for (size_t t = 0; t < mesh.triangles.size(); ++t)
      if (!drop[t]) kept.push_back(mesh.triangles[t]);
    mesh.triangles = std::move(kept);
  }
  // Noise (isotropic Gaussian per vertex), then the rigid placement.
  const double sigma = spec.noise_rel * spec.r_eq_m;
  for (Vec3& v : mesh.vertices) {
    const Vec3 g = standard_normal_vec3(rng);
    v = rotation * (v + sigma * g) + offset;
  }
  // Compact away vertices no triangle uses (after holes).
  std::vector<int> remap(mesh.vertices.size(), -1);
  std::vector<Vec3> used;
  for (Triangle& t : mesh.triangles)
    for (int& i : t) {
      if (remap[i] < 0) {
        remap[i] = static_cast<int>(used.size());
        used.push_back(mesh.vertices[i]);
      }
      i = remap[i];
    }
  mesh.vertices = std::move(used);

  out.truth = local.transformed(rotation, offset);
  out.mesh = std::move(mesh);
  double min_area = std::numeric_limits<double>::infinity();
  for (int f = 0; f < out.truth.num_faces(); ++f) min_area = std::min(min_area, out.truth.face_area(f));
  out.min_face_fraction = min_area / out.truth.surface_area();
  return out;
}

}  // namespace

nlohmann::json truth_json(const SyntheticScan& scan, const std::string& units, double seed_note) {
  const double k = units == "mm" ? 1000.0 : 1.0;
  const ConvexPolyhedron& p = scan.truth;
  nlohmann::json planes = nlohmann::json::array(), fractions = nlohmann::json::array();
  for (int f = 0; f < p.num_faces(); ++f) {
    const Plane& pl = p.planes()[f];
    planes.push_back({{"n", {pl.n.x(), pl.n.y(), pl.n.z()}}, {"d", pl.d * k}});
    fractions.push_back(p.face_area(f) / p.surface_area());
  }
  nlohmann::json vertices = nlohmann::json::array();
  for (const Vec3& v : p.vertices()) vertices.push_back({v.x() * k, v.y() * k, v.z() * k});
  nlohmann::json j = {{"format", "ballast-synthetic-scan-truth"},
                      {"version", 1},
                      {"units", units},
                      {"faces", p.num_faces()},
                      {"vertices", p.num_vertices()},
                      {"volume_m3", p.volume()},
                      {"surface_m2", p.surface_area()},
                      {"r_eq_m", p.r_eq()},
                      {"min_face_fraction", scan.min_face_fraction},
                      {"sieve_size_m", minimal_width_box(p).intermediate_m},
                      {"smallest_crease_deg", smallest_crease_deg(p)},
                      {"planes", planes},
                      {"face_area_fractions", fractions},
                      {"polyhedron_vertices", vertices},
                      {"polyhedron_faces", p.faces()},
                      {"scan", {{"triangles", scan.mesh.triangles.size()},
                                {"vertices", scan.mesh.vertices.size()},
                                {"form", to_string(scan.spec.form)},
                                {"noise_rel", scan.spec.noise_rel},
                                {"holes", scan.spec.holes},
                                {"min_crease_deg", scan.spec.min_crease_deg}}}};
  if (seed_note >= 0) j["seed"] = seed_note;
  return j;
}

TriangleMesh sample_point_cloud(const TriangleMesh& mesh, int points, Rng& rng, double noise_abs) {
  if (mesh.triangles.empty()) throw GeometryError("point-cloud sampling: the mesh has no triangles");
  if (points < 1) throw GeometryError("point-cloud sampling: at least 1 point, asked for " + std::to_string(points));
  std::vector<double> cumulative_area;
  double total = 0;
  for (size_t t = 0; t < mesh.triangles.size(); ++t) {
    total += 0.5 * mesh.triangle_normal_area2(static_cast<int>(t)).norm();
    cumulative_area.push_back(total);
  }
  if (!(total > 0)) throw GeometryError("point-cloud sampling: the mesh has no area");
  TriangleMesh cloud;
  for (int i = 0; i < points; ++i) {
    const double at = uniform01(rng) * total;
    const size_t t = std::min<size_t>(std::upper_bound(cumulative_area.begin(), cumulative_area.end(), at) - cumulative_area.begin(),
                                      mesh.triangles.size() - 1);
    // Uniform on the triangle: the square root folds the unit square onto it without bias.
    const double r1 = std::sqrt(uniform01(rng)), r2 = uniform01(rng);
    const Triangle& f = mesh.triangles[t];
    Vec3 x = (1 - r1) * mesh.vertices[f[0]] + r1 * (1 - r2) * mesh.vertices[f[1]] + r1 * r2 * mesh.vertices[f[2]];
    if (noise_abs > 0) x += noise_abs * standard_normal_vec3(rng);
    cloud.vertices.push_back(x);
  }
  return cloud;
}

void write_xyz(const TriangleMesh& cloud, const std::string& path, double scale) {
  io::write_file_atomically(path, [&](std::ostream& out) {
    char line[96];
    for (const Vec3& v : cloud.vertices) {
      std::snprintf(line, sizeof line, "%.9g %.9g %.9g\n", v.x() * scale, v.y() * scale, v.z() * scale);
      out << line;
    }
  });
}

void write_binary_stl(const TriangleMesh& mesh, const std::string& path, double scale) {
  io::write_file_atomically(path, [&](std::ostream& out) {
    char header[80] = {};
    std::snprintf(header, sizeof header, "ballast synthetic scan");
    out.write(header, 80);
    put<uint32_t>(out, static_cast<uint32_t>(mesh.triangles.size()));
    for (size_t t = 0; t < mesh.triangles.size(); ++t) {
      const Vec3 nrm = mesh.triangle_normal_area2(static_cast<int>(t)).normalized();
      for (int i = 0; i < 3; ++i) put<float>(out, static_cast<float>(nrm(i)));
      for (int v : mesh.triangles[t])
        for (int i = 0; i < 3; ++i) put<float>(out, static_cast<float>(mesh.vertices[v](i) * scale));
      put<uint16_t>(out, 0);
    }
  });
}

void write_binary_ply(const TriangleMesh& mesh, const std::string& path, double scale) {
  io::write_file_atomically(path, [&](std::ostream& out) {
    out << "ply\nformat binary_little_endian 1.0\ncomment ballast synthetic scan\nelement vertex "
        << mesh.vertices.size() << "\nproperty float x\nproperty float y\nproperty float z\nelement face "
        << mesh.triangles.size() << "\nproperty list uchar int vertex_indices\nend_header\n";
    for (const Vec3& v : mesh.vertices)
      for (int i = 0; i < 3; ++i) put<float>(out, static_cast<float>(v(i) * scale));
    for (const Triangle& t : mesh.triangles) {
      put<uint8_t>(out, 3);
      for (int v : t) put<int32_t>(out, v);
    }
  });
}

void write_ascii_obj(const TriangleMesh& mesh, const std::string& path, double scale) {
  io::write_file_atomically(path, [&](std::ostream& out) {
    out << "# ballast synthetic scan\n";
    char line[96];
    for (const Vec3& v : mesh.vertices) {
      std::snprintf(line, sizeof line, "v %.7g %.7g %.7g\n", v.x() * scale, v.y() * scale, v.z() * scale);
      out << line;
    }
    for (const Triangle& t : mesh.triangles) out << "f " << t[0] + 1 << ' ' << t[1] + 1 << ' ' << t[2] + 1 << '\n';
  });
}

}  // namespace ballast::scan
