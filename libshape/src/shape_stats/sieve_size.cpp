#include "ballast/shape/shape_stats/sieve_size.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

namespace ballast {
namespace {

using Vec2 = Eigen::Vector2d;

struct Edge {
  int a, b;    // vertex indices
  int f1, f2;  // the two faces it separates
};

// Working memory reused between calls (one set per thread): the box is computed once per generated
// rock, and without reuse its dozen small allocations cost as much as the geometry.
struct Scratch {
  std::vector<int> antipode, adj_start, adj, fill, face_of;
  std::vector<Vec2> projected, hull;
  std::vector<Vec3> normals;
  std::vector<Edge> edges;
};
Scratch& scratch() {
  thread_local Scratch s;
  return s;
}

// Ties: directions within kTie radians, and supports within kTie times the edge between them, are
// equal. Exactly symmetric shapes (boxes, cubes, prisms, fragments cut from them) are made of ties
// that rounding breaks at random, at 1e-16 to 1e-13 relative; a generic rock has no such near-ties,
// so this changes nothing there.
constexpr double kTie = 1e-9;

double cross2(const Vec2& o, const Vec2& a, const Vec2& b) {
  return (a.x() - o.x()) * (b.y() - o.y()) - (a.y() - o.y()) * (b.x() - o.x());
}

// Andrew's monotone chain into `h`; collinear points dropped. Counter-clockwise, no repeated first point.
void hull_2d(std::vector<Vec2>& pts, std::vector<Vec2>& h) {
  std::sort(pts.begin(), pts.end(),
            [](const Vec2& a, const Vec2& b) { return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y()); });
  if (pts.size() < 3) {
    h = pts;
    return;
  }
  h.resize(2 * pts.size());
  size_t k = 0;
  for (size_t i = 0; i < pts.size(); ++i) {
    while (k >= 2 && cross2(h[k - 2], h[k - 1], pts[i]) <= 0) --k;
    h[k++] = pts[i];
  }
  for (size_t i = pts.size() - 1, t = k + 1; i-- > 0;) {
    while (k >= t && cross2(h[k - 2], h[k - 1], pts[i]) <= 0) --k;
    h[k++] = pts[i];
  }
  h.resize(k - 1);
}

SieveBox box_from(std::span<const Vec3> points, std::span<const Vec3> unit_normals, const std::vector<Edge>& edges) {
  if (points.size() < 4)
    throw GeometryError("sieve size: needs at least 4 vertices, got " + std::to_string(points.size()));
  if (unit_normals.size() < 4)
    throw GeometryError("sieve size: needs at least 4 faces, got " + std::to_string(unit_normals.size()));
  // Step 1a: face against vertex. The width along each face normal; the vertex of least support
  // (the face's antipode) starts the walks of step 1b.
  double best = std::numeric_limits<double>::infinity(), widest = 0.0;
  Vec3 axis = Vec3::UnitZ();
  Scratch& w = scratch();
  std::vector<int>& antipode = w.antipode;
  antipode.assign(unit_normals.size(), 0);
  for (size_t f = 0; f < unit_normals.size(); ++f) {
    const Vec3& n = unit_normals[f];
    double lo = std::numeric_limits<double>::infinity(), hi = -lo;
    for (size_t v = 0; v < points.size(); ++v) {
      const double s = n.dot(points[v]);
      if (s < lo) lo = s, antipode[f] = static_cast<int>(v);
      hi = std::max(hi, s);
    }
    if (hi - lo < best) best = hi - lo, axis = n;
    widest = std::max(widest, hi - lo);
  }
  // Step 1b: edge against edge. The Gauss image of edge e is the great arc of directions from the
  // normal A of one of its faces to the normal B of the other; along it e is the far support. Walk
  // the near support along the same directions: start at the antipode of A and, as the direction
  // turns toward B, step to the neighbour vertex whose support overtakes the current one. Each step
  // crosses an edge antipodal to e, at a direction c normal to both edges, and the width there is
  // c·(x_e - x_v). Every antipodal pair is met, in O(E + antipodal pairs) work, not O(E^2).
  std::vector<int>&adj_start = w.adj_start, &adj = w.adj;
  adj_start.assign(points.size() + 1, 0);
  for (const Edge& e : edges) ++adj_start[e.a + 1], ++adj_start[e.b + 1];
  for (size_t v = 0; v < points.size(); ++v) adj_start[v + 1] += adj_start[v];
  adj.resize(adj_start.back());
  {
    std::vector<int>& fill = w.fill;
    fill.assign(adj_start.begin(), adj_start.end() - 1);
    for (const Edge& e : edges) adj[fill[e.a]++] = e.b, adj[fill[e.b]++] = e.a;
  }
  // Position along an arc from A of the direction with components (x, y) = (c·A, c·A_perp), c of
  // any length: a signed "diamond angle", monotone in the true angle on (-pi, pi] and free of sqrt
  // and atan2, which would dominate the walk. Signed, so that a crossing a rounding error before A
  // (a tie at A, as on every face with a parallel opposite face) is just below 0, where the tie
  // test of the walk sees it.
  auto position = [](double x, double y) {
    return std::copysign(1.0 - x / (std::abs(x) + std::abs(y)), y);  // branch-free
  };
  // Each antipodal pair is crossed twice, at c on one edge's arc and at -c on the other's, so only
  // the part of every arc with c_z >= 0 is walked (from an endpoint in that half-space), halving
  // the work. A minor arc meets the plane z = 0 at most once, so that part is one piece. A pair at
  // c_z = 0 up to rounding is walked on both arcs rather than risk neither.
  for (const Edge& e : edges) {
    const bool from_f1 = unit_normals[e.f1].z() >= -kTie;
    if (!from_f1 && unit_normals[e.f2].z() < -kTie) continue;  // all of this arc has c_z < 0
    const Vec3& A = unit_normals[from_f1 ? e.f1 : e.f2];
    const Vec3& B = unit_normals[from_f1 ? e.f2 : e.f1];
    const Vec3 arc = A.cross(B);                 // the arc's pole (not normalised: only directions matter)
    if (!(arc.squaredNorm() > 0.0)) continue;    // coplanar faces: no arc
    const Vec3 A_perp = arc.cross(A);            // tangent at A, toward B
    const double perp_scale = 1.0 / arc.norm();  // A_perp has length |arc|
    const double end = position(A.dot(B), A_perp.dot(B) * perp_scale);
    // The direction on the arc where neighbour `to`'s support overtakes `from`'s is c ⟂ (x_to -
    // x_from), at `position` p. A crossing up to kTie before `here` is a tie there (on a face
    // normal, where all of that face's vertices tie) that rounding put behind: `to` is the lower
    // one from here on, so it is taken.
    auto crossing = [&](int from, int to) {
      const Vec3 c = arc.cross(points[to] - points[from]);
      return position(c.dot(A), c.dot(A_perp) * perp_scale);
    };
    // An edge along the pole (the far copy of e on a box or a prism) keeps its ends tied along the
    // whole arc: its "crossing" is rounding noise. The width against such an edge is concave along
    // the arc, least at its ends, which are face normals (step 1a); and where the walk must leave
    // the edge it can from either end, at a face normal (a tie). Checked on the chosen step only
    // (rarely true), not on every neighbour.
    const double tie2_arc2 = kTie * kTie * arc.squaredNorm();
    auto along_pole = [&](const Vec3& c, const Vec3& d) { return c.squaredNorm() <= tie2_arc2 * d.squaredNorm(); };
    double here = 0.0;
    int v = antipode[from_f1 ? e.f1 : e.f2];
    for (size_t step = 0; step < points.size(); ++step) {
      int next = -1;
      double next_pos = std::numeric_limits<double>::infinity();
      for (int k = adj_start[v]; k < adj_start[v + 1]; ++k) {
        const double pos = crossing(v, adj[k]);
        const bool take = (pos >= here - kTie) & (pos < next_pos);
        next = take ? adj[k] : next;
        next_pos = take ? pos : next_pos;
      }
      if (next < 0) break;
      Vec3 c = arc.cross(points[next] - points[v]);
      if (along_pole(c, points[next] - points[v])) {  // rare: choose again without such edges
        next = -1;
        next_pos = std::numeric_limits<double>::infinity();
        for (int k = adj_start[v]; k < adj_start[v + 1]; ++k) {
          const double pos = crossing(v, adj[k]);
          const Vec3 d = points[adj[k]] - points[v];
          if (pos >= here - kTie && pos < next_pos && !along_pole(arc.cross(d), d)) next = adj[k], next_pos = pos;
        }
        if (next < 0) break;
        c = arc.cross(points[next] - points[v]);
      }
      if (next_pos > end) break;
      c.normalize();
      if (c.z() < -kTie) break;
      // A tie step (at `here`, up to kTie) is not a crossing: several vertices tie only on a face
      // normal, whose width step 1a has; and there c is noise enough to understate it.
      if (next_pos > here + kTie) {
        const double width = c.dot(points[e.a] - points[v]);
        if (width < best) best = width, axis = c;
      }
      v = next, here = std::max(here, next_pos);
    }
  }
  // Step 2: exact minimal width of the outline projected on the plane perpendicular to `axis`.
  const Vec3 u = axis.unitOrthogonal(), v = axis.cross(u);
  std::vector<Vec2>& projected = w.projected;
  projected.clear();
  for (const Vec3& p : points) projected.emplace_back(u.dot(p), v.dot(p));
  std::vector<Vec2>& h = w.hull;
  hull_2d(projected, h);
  // Vertices that project onto one point (the ends of every edge along the axis, as on a box) leave
  // hull edges of rounding length whose direction is noise, and the hull's convexity there too: the
  // width measured from such an edge can be less than the outline's. Edges shorter than kTie times
  // the rock are skipped; the least width moves by at most twice their length.
  const double shortest = kTie * widest;
  double width2 = std::numeric_limits<double>::infinity(), length2 = 0.0;
  for (size_t i = 0; i < h.size(); ++i) {
    const Vec2 e = h[(i + 1) % h.size()] - h[i];
    const double len = e.norm();
    if (!(len > shortest)) continue;
    const Vec2 t = e / len, n(-t.y(), t.x());
    double wmax = 0.0, tlo = std::numeric_limits<double>::infinity(), thi = -tlo;
    for (const Vec2& q : h) {
      wmax = std::max(wmax, std::abs(n.dot(q - h[i])));
      const double s = t.dot(q);
      tlo = std::min(tlo, s);
      thi = std::max(thi, s);
    }
    if (wmax < width2) width2 = wmax, length2 = thi - tlo;
  }
  if (!std::isfinite(width2)) width2 = length2 = 0.0;  // degenerate outline
  double e[3] = {best, width2, length2};
  std::sort(e, e + 3);
  SieveBox box;
  box.small_m = e[0];
  box.intermediate_m = e[1];
  box.large_m = e[2];
  box.small_axis = axis;
  return box;
}

}  // namespace

SieveBox minimal_width_box(const ConvexPolyhedron& rock) {
  // Own vectors, not the scratch ones: box_from uses those.
  std::vector<Vec3> normals;
  normals.reserve(rock.planes().size());
  for (const Plane& p : rock.planes()) normals.push_back(p.n);
  std::vector<Edge> edges;
  edges.reserve(rock.face_indices().size() / 2);
  const auto& start = rock.face_start();
  const auto& idx = rock.face_indices();
  const auto& nb = rock.face_neighbours();
  for (int f = 0; f < rock.num_faces(); ++f)
    for (int k = start[f]; k < start[f + 1]; ++k)
      if (nb[k] > f) edges.push_back({idx[k], idx[k + 1 < start[f + 1] ? k + 1 : start[f]], f, nb[k]});
  return box_from(rock.vertices(), normals, edges);
}

SieveBox minimal_width_box(std::span<const Vec3> vertices, const std::vector<std::vector<int>>& faces) {
  const int nv = static_cast<int>(vertices.size());
  Scratch& w = scratch();  // normals, face_of and edges are not touched by box_from
  std::vector<Vec3>& normals = w.normals;
  normals.resize(faces.size());
  for (size_t f = 0; f < faces.size(); ++f) {
    Vec3 n = Vec3::Zero();  // Newell
    for (size_t k = 0; k < faces[f].size(); ++k)
      n += vertices[faces[f][k]].cross(vertices[faces[f][(k + 1) % faces[f].size()]]);
    normals[f] = n.normalized();
  }
  // Each edge once, from the face on the side where it runs a->b with a < b; its twin b->a gives
  // the other face. A dense nv x nv table is fastest for rock-sized meshes.
  std::vector<int>& face_of = w.face_of;
  face_of.assign(static_cast<size_t>(nv) * nv, -1);
  for (size_t f = 0; f < faces.size(); ++f)
    for (size_t k = 0; k < faces[f].size(); ++k)
      face_of[static_cast<size_t>(faces[f][k]) * nv + faces[f][(k + 1) % faces[f].size()]] = static_cast<int>(f);
  std::vector<Edge>& edges = w.edges;
  edges.clear();
  for (size_t f = 0; f < faces.size(); ++f)
    for (size_t k = 0; k < faces[f].size(); ++k) {
      const int a = faces[f][k], b = faces[f][(k + 1) % faces[f].size()];
      const int g = face_of[static_cast<size_t>(b) * nv + a];
      if (a < b && g >= 0) edges.push_back({a, b, static_cast<int>(f), g});
    }
  return box_from(vertices, normals, edges);
}

double sieve_size_m(const ConvexPolyhedron& rock) { return minimal_width_box(rock).intermediate_m; }

}  // namespace ballast
