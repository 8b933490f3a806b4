#include "ballast/shape/shape_stats/descriptors.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numeric>

#include "ballast/shape/shape_stats/shape_statistics.h"
#include "ballast/shape/shape_stats/sieve_size.h"
#include "kernel/polytope_clipper.h"

namespace ballast {

std::string SmallFaceFilter::text() const {
  char a[32], b[32];
  std::snprintf(a, sizeof a, "%g", 100.0 * min_face_area_fraction);
  std::snprintf(b, sizeof b, "%g", min_edge_length_ratio);
  return std::string("faces smaller than ") + a +
         " % of the rock's surface are removed (their planes dropped, the rest intersected again); then edges "
         "shorter than " +
         b + " r_eq are contracted (their vertices count as one)";
}

void PooledValues::clear() {
  face_area_m2.clear();
  face_area_fraction.clear();
  face_angle_rad.clear();
  dihedral_angle_rad.clear();
  face_area_fraction_filtered.clear();
  face_angle_filtered_rad.clear();
  dihedral_angle_filtered_rad.clear();
}

ConvexPolyhedron regularised(const ConvexPolyhedron& rock, const SmallFaceFilter& filter) {
  const double min_area = filter.min_face_area_fraction * rock.surface_area();
  std::vector<Plane> kept;
  kept.reserve(rock.planes().size());
  for (int f = 0; f < rock.num_faces(); ++f)
    if (rock.face_area(f) >= min_area) kept.push_back(rock.planes()[f]);
  if (kept.size() == rock.planes().size() || kept.size() < 4) return rock;
  try {
    return ConvexPolyhedron::from_halfspaces(kept);
  } catch (const GeometryError&) {
    return rock;  // unbounded without the small faces (rare): the rock as it is
  }
}

namespace {

struct Scratch {
  std::vector<int> parent, face_classes;
  std::vector<double> area;
  std::vector<int> used, loop_vertices, loop_start;
  detail::PolytopeClipper clipper;
};
Scratch& scratch() {
  thread_local Scratch s;
  return s;
}

int find_root(std::vector<int>& parent, int v) {
  while (parent[v] != v) v = parent[v] = parent[parent[v]];
  return v;
}

// Faces and vertices after contracting the edges shorter than `short_edge`, of a polytope given by
// its vertex positions and face loops (loop(f) returns the span of vertex indices of face f):
// vertices are the classes of used vertices joined by short edges, faces those with at least 3
// distinct classes. Faces with drop(f) are skipped and all their vertices joined into one class (the
// fallback when the polytope without the small faces is unbounded).
template <class Loop, class Drop>
void short_edge_counts(std::span<const Vec3> v, int num_faces, Loop loop, Drop drop, double short_edge, int* faces,
                       int* vertices) {
  Scratch& w = scratch();
  w.parent.resize(v.size());
  std::iota(w.parent.begin(), w.parent.end(), 0);
  w.used.assign(v.size(), 0);
  auto join = [&](int a, int b) {
    const int ra = find_root(w.parent, a), rb = find_root(w.parent, b);
    if (ra != rb) w.parent[std::max(ra, rb)] = std::min(ra, rb);
  };
  for (int f = 0; f < num_faces; ++f) {
    const bool dropped = drop(f);
    const auto l = loop(f);
    const size_t m = l.size();
    for (size_t k = 0; k < m; ++k) {
      const int a = l[k], b = l[(k + 1) % m];
      w.used[a] = 1;
      // Each edge once: it runs a -> b in one face and b -> a in the other.
      if (dropped || (a < b && (v[a] - v[b]).norm() < short_edge)) join(a, b);
    }
  }
  int classes = 0;
  for (size_t i = 0; i < v.size(); ++i)
    classes += w.used[i] && find_root(w.parent, static_cast<int>(i)) == static_cast<int>(i);
  int kept = 0;
  for (int f = 0; f < num_faces; ++f) {
    if (drop(f)) continue;
    w.face_classes.clear();
    for (int x : loop(f)) w.face_classes.push_back(find_root(w.parent, x));
    std::sort(w.face_classes.begin(), w.face_classes.end());
    kept += std::unique(w.face_classes.begin(), w.face_classes.end()) - w.face_classes.begin() >= 3;
  }
  *faces = kept;
  *vertices = classes;
}

}  // namespace

RockDescriptors describe_rock(const ConvexPolyhedron& rock, const SmallFaceFilter& filter, PooledValues* pooled) {
  if (rock.empty()) throw GeometryError("shape descriptors: empty polyhedron");
  RockDescriptors d;
  d.faces = rock.num_faces();
  d.vertices = rock.num_vertices();
  d.edges = rock.num_edges();
  d.volume_m3 = rock.volume();
  d.surface_area_m2 = rock.surface_area();
  d.r_eq_m = rock.r_eq();
  if (!(d.volume_m3 > 0.0) || !(d.surface_area_m2 > 0.0))
    throw GeometryError("shape descriptors: polyhedron without volume or surface");

  const auto& idx = rock.face_indices();
  const auto& start = rock.face_start();
  const auto& nb = rock.face_neighbours();
  const auto& v = rock.vertices();
  const auto& planes = rock.planes();
  const double A = d.surface_area_m2;

  Scratch& w = scratch();
  w.area.resize(d.faces);
  const double short_edge = filter.min_edge_length_ratio * d.r_eq_m;
  Mat3 F = Mat3::Zero();
  for (int f = 0; f < d.faces; ++f) {
    const double af = rock.face_area(f);
    w.area[f] = af;
    const Vec3& n = planes[f].n;
    F.noalias() += af * (n * n.transpose());
    if (pooled) {
      pooled->face_area_m2.push_back(af);
      pooled->face_area_fraction.push_back(af / A);
    }
    const int m = start[f + 1] - start[f];
    for (int k = 0; k < m; ++k) {
      const int here_i = idx[start[f] + k];
      const int next_i = idx[start[f] + (k + 1) % m];
      if (pooled) {
        const Vec3& prev = v[idx[start[f] + (k + m - 1) % m]];
        const Vec3 a = prev - v[here_i], b = v[next_i] - v[here_i];
        pooled->face_angle_rad.push_back(std::atan2(a.cross(b).norm(), a.dot(b)));
      }
      const int g = nb[start[f] + k];
      if (g > f) {  // each edge once
        if (pooled) {
          const Vec3& n2 = planes[g].n;
          pooled->dihedral_angle_rad.push_back(M_PI - std::atan2(n.cross(n2).norm(), n.dot(n2)));
        }
      }
    }
  }
  // Filtered counts: drop the planes of the small faces and intersect the rest (the neighbours grow
  // over the gap, as if the small face had never been cut), then contract the short edges.
  const double min_area = filter.min_face_area_fraction * A;
  const bool any_small = std::any_of(w.area.begin(), w.area.end(), [&](double a) { return a < min_area; });
  auto rock_loop = [&](int f) { return rock.face(f); };
  auto none = [](int) { return false; };
  if (!any_small) {
    short_edge_counts(rock.vertices(), d.faces, rock_loop, none, short_edge, &d.faces_filtered, &d.vertices_filtered);
  } else {
    // Clip a box five times the rock's size by the large faces' planes (the kernel's clipper, as
    // from_halfspaces does, without building and validating a polyhedron: only counts are needed).
    detail::PolytopeClipper& clipper = w.clipper;
    const double size = rock.length_scale();
    const Vec3 margin = Vec3::Constant(2.0 * size);
    clipper.set_box(rock.bounds().lo - margin, rock.bounds().hi + margin);
    bool bounded = true;
    for (int f = 0; f < d.faces && bounded; ++f)
      if (w.area[f] >= min_area) bounded = clipper.clip(planes[f].n, planes[f].d, f, 1e-13 * size);
    bounded = bounded && !clipper.has_label_in(-6, -1);
    if (bounded) {
      auto clip_loop = [&](int f) {
        return std::span<const int>(w.loop_vertices.data() + w.loop_start[f], w.loop_start[f + 1] - w.loop_start[f]);
      };
      w.loop_vertices.clear();
      w.loop_start.assign(1, 0);
      for (int f = 0; f < clipper.num_faces(); ++f) {
        for (int k = clipper.loop_begin(f); k < clipper.loop_end(f); ++k)
          w.loop_vertices.push_back(clipper.loop_vertex(k));
        w.loop_start.push_back(static_cast<int>(w.loop_vertices.size()));
      }
      short_edge_counts(clipper.positions(), clipper.num_faces(), clip_loop, none, short_edge, &d.faces_filtered,
                        &d.vertices_filtered);
    } else {
      // Without its small faces the rock would grow beyond the box (nearly parallel neighbours): join
      // each small face's vertices into one instead.
      short_edge_counts(
          rock.vertices(), d.faces, rock_loop, [&](int f) { return w.area[f] < min_area; }, short_edge,
          &d.faces_filtered, &d.vertices_filtered);
    }
  }
  d.edges_filtered = d.vertices_filtered + d.faces_filtered - 2;
  if (pooled) {
    // The per-face values of the regularised rock, by the match's own code (ShapeStatistics::add).
    ShapeStatistics reg;
    reg.add(any_small ? regularised(rock, filter) : rock);
    auto append = [](std::vector<double>& to, const std::vector<double>& from) {
      to.insert(to.end(), from.begin(), from.end());
    };
    append(pooled->face_area_fraction_filtered, reg.face_area_fractions);
    append(pooled->face_angle_filtered_rad, reg.face_angles_rad);
    append(pooled->dihedral_angle_filtered_rad, reg.dihedral_angles_rad);
  }

  const Vec3 e = principal_extents(rock);
  d.L_m = e(0), d.I_m = e(1), d.S_m = e(2);
  d.elongation = d.I_m / d.L_m;
  d.flatness = d.S_m / d.I_m;
  d.L_over_S = d.L_m / d.S_m;
  d.sphericity = std::cbrt(M_PI) * std::pow(6.0 * d.volume_m3, 2.0 / 3.0) / A;

  Eigen::SelfAdjointEigenSolver<Mat3> eig(F / A, Eigen::EigenvaluesOnly);
  const Vec3 ev = eig.eigenvalues();  // ascending
  d.sot_F1 = ev(2), d.sot_F2 = ev(1), d.sot_F3 = ev(0);
  d.sot_elongation = d.sot_F3 / d.sot_F2;
  d.sot_flatness = d.sot_F2 / d.sot_F1;

  const SieveBox box = minimal_width_box(rock);
  d.box_L_m = box.large_m, d.box_I_m = box.intermediate_m, d.box_S_m = box.small_m;
  d.sieve_size_m = box.intermediate_m;
  d.mean_face_area_m2 = A / d.faces;
  return d;
}

SetDescriptors describe_set(std::span<const ConvexPolyhedron> rocks, const SmallFaceFilter& filter) {
  SetDescriptors s;
  s.filter = filter;
  s.rocks.reserve(rocks.size());
  for (const auto& r : rocks) s.rocks.push_back(describe_rock(r, filter, &s.pooled));
  return s;
}

namespace {

struct PerRock {
  const char* name;
  const char* unit;
  const char* label;
  const char* display_unit;
  double factor;
  double RockDescriptors::*field;
};
struct PerRockInt {
  const char* name;
  const char* label;
  int RockDescriptors::*field;
};

constexpr PerRockInt kCounts[] = {
    {"faces_filtered", "faces (filtered)", &RockDescriptors::faces_filtered},
    {"vertices_filtered", "vertices (filtered)", &RockDescriptors::vertices_filtered},
    {"edges_filtered", "edges (filtered)", &RockDescriptors::edges_filtered},
    {"faces", "faces (as built)", &RockDescriptors::faces},
    {"vertices", "vertices (as built)", &RockDescriptors::vertices},
    {"edges", "edges (as built)", &RockDescriptors::edges},
};

const PerRock kScalars[] = {
    {"volume_m3", "m^3", "volume", "cm³", 1e6, &RockDescriptors::volume_m3},
    {"surface_area_m2", "m^2", "surface area", "cm²", 1e4, &RockDescriptors::surface_area_m2},
    {"r_eq_m", "m", "equivalent radius r_eq", "mm", 1e3, &RockDescriptors::r_eq_m},
    {"L_m", "m", "L (principal axes)", "mm", 1e3, &RockDescriptors::L_m},
    {"I_m", "m", "I (principal axes)", "mm", 1e3, &RockDescriptors::I_m},
    {"S_m", "m", "S (principal axes)", "mm", 1e3, &RockDescriptors::S_m},
    {"elongation", "1", "elongation I/L", "1", 1.0, &RockDescriptors::elongation},
    {"flatness", "1", "flatness S/I", "1", 1.0, &RockDescriptors::flatness},
    {"L_over_S", "1", "flat-and-elongated L/S", "1", 1.0, &RockDescriptors::L_over_S},
    {"sphericity", "1", "Wadell sphericity", "1", 1.0, &RockDescriptors::sphericity},
    {"sot_F1", "1", "orientation tensor F1", "1", 1.0, &RockDescriptors::sot_F1},
    {"sot_F2", "1", "orientation tensor F2", "1", 1.0, &RockDescriptors::sot_F2},
    {"sot_F3", "1", "orientation tensor F3", "1", 1.0, &RockDescriptors::sot_F3},
    {"sot_elongation", "1", "orientation index F3/F2", "1", 1.0, &RockDescriptors::sot_elongation},
    {"sot_flatness", "1", "orientation index F2/F1", "1", 1.0, &RockDescriptors::sot_flatness},
    {"box_L_m", "m", "L (minimal-width box)", "mm", 1e3, &RockDescriptors::box_L_m},
    {"box_I_m", "m", "I (minimal-width box)", "mm", 1e3, &RockDescriptors::box_I_m},
    {"box_S_m", "m", "S (minimal-width box)", "mm", 1e3, &RockDescriptors::box_S_m},
    {"sieve_size_m", "m", "sieve size", "mm", 1e3, &RockDescriptors::sieve_size_m},
    {"mean_face_area_m2", "m^2", "mean face area per rock", "mm²", 1e6, &RockDescriptors::mean_face_area_m2},
};

std::vector<double> to_degrees(const std::vector<double>& rad) {
  std::vector<double> out(rad.size());
  for (size_t i = 0; i < rad.size(); ++i) out[i] = rad[i] * (180.0 / M_PI);
  return out;
}

}  // namespace

std::vector<Statistic> SetDescriptors::statistics() const {
  std::vector<Statistic> out;
  for (const auto& c : kCounts) {
    Statistic s{c.name, "1", c.label, false, "1", 1.0, {}};
    s.values.reserve(rocks.size());
    for (const auto& r : rocks) s.values.push_back(r.*(c.field));
    out.push_back(std::move(s));
  }
  for (const auto& c : kScalars) {
    Statistic s{c.name, c.unit, c.label, false, c.display_unit, c.factor, {}};
    s.values.reserve(rocks.size());
    for (const auto& r : rocks) s.values.push_back(r.*(c.field));
    out.push_back(std::move(s));
  }
  out.push_back({"face_area_m2", "m^2", "face area", true, "mm²", 1e6, pooled.face_area_m2});
  out.push_back({"face_area_fraction", "1", "face area / surface", true, "1", 1.0, pooled.face_area_fraction});
  out.push_back({"face_angle_deg", "deg", "face polygon angle", true, "deg", 1.0, to_degrees(pooled.face_angle_rad)});
  out.push_back(
      {"dihedral_angle_deg", "deg", "dihedral angle", true, "deg", 1.0, to_degrees(pooled.dihedral_angle_rad)});
  out.push_back({"face_area_fraction_filtered", "1", "face area / surface (filtered)", true, "1", 1.0,
                 pooled.face_area_fraction_filtered});
  out.push_back({"face_angle_filtered_deg", "deg", "face polygon angle (filtered)", true, "deg", 1.0,
                 to_degrees(pooled.face_angle_filtered_rad)});
  out.push_back({"dihedral_angle_filtered_deg", "deg", "dihedral angle (filtered)", true, "deg", 1.0,
                 to_degrees(pooled.dihedral_angle_filtered_rad)});
  return out;
}

std::vector<std::string> rock_csv_header() {
  std::vector<std::string> h;
  for (const auto& c : kCounts) h.push_back(c.name);
  for (const auto& c : kScalars) h.push_back(c.name);
  return h;
}

std::vector<double> rock_csv_values(const RockDescriptors& d) {
  std::vector<double> v;
  for (const auto& c : kCounts) v.push_back(d.*(c.field));
  for (const auto& c : kScalars) v.push_back(d.*(c.field));
  return v;
}

}  // namespace ballast
