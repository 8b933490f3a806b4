#include "ballast/shape/generate/chipping.h"

#include <cmath>
#include <limits>
#include <stdexcept>
#include <vector>

#include "ballast/shape/io/number_text.h"
#include "kernel/polytope_clipper.h"

namespace ballast::generate {
namespace {

std::uint64_t splitmix64(std::uint64_t& state) {
  std::uint64_t z = (state += 0x9E3779B97F4A7C15ULL);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}

}  // namespace

void validate_chip_settings(const ChipSettings& c) {
  if (!(c.mean_count >= 0.0 && c.mean_count <= kMaxChipMeanCount))
    throw std::invalid_argument("chips: expected a mean number of chips per rock from 0 to " +
                                io::exact_decimal(kMaxChipMeanCount) + ", got " + io::exact_decimal(c.mean_count));
  if (!(c.count_spread >= 0.0 && c.count_spread <= 1.0))
    throw std::invalid_argument("chip count spread: expected 0 to 1, got " + io::exact_decimal(c.count_spread));
  if (!(c.depth_lo > 0.0 && c.depth_lo <= c.depth_hi && c.depth_hi < 1.0))
    throw std::invalid_argument("chip depth: expected fractions of r_eq with 0 < LO <= HI < 1, got " +
                                io::exact_decimal(c.depth_lo) + "/" + io::exact_decimal(c.depth_hi));
}

nlohmann::json to_json(const ChipSettings& c) {
  return {{"mean_count", c.mean_count},
          {"count_spread", c.count_spread},
          {"count_distribution", "Poisson(m) per rock, m = mean_count * (1 + count_spread * (2 w - 1)), w ~ U(0, 1)"},
          {"depth_over_r_eq_uniform", {c.depth_lo, c.depth_hi}},
          {"rule",
           "each chip is a blow from a uniformly random direction u: the plane perpendicular to u at the given depth "
           "below the rock's support point along u (capped at half the centroid's distance to it) cuts off the "
           "corner; chips in turn, after form and rotation, before sizing"},
          {"rng", "splitmix64 stream keyed by (seed, cell index): count by Poisson inversion, then per chip its depth and direction"}};
}

ChipStream::ChipStream(std::uint64_t seed, std::uint64_t index) {
  std::uint64_t s = seed ^ 0x6368697073ULL;  // "chips": a stream apart from the main generator's
  state_ = splitmix64(s);
  state_ ^= index * 0xD1B54A32D192ED03ULL;
  splitmix64(state_);
}

double ChipStream::uniform01() { return static_cast<double>(splitmix64(state_) >> 11) * 0x1.0p-53; }

int draw_chip_count(const ChipSettings& c, ChipStream& stream) {
  const double w = stream.uniform01(), u = stream.uniform01();
  return poisson_from_uniform(c.mean_count * (1.0 + c.count_spread * (2.0 * w - 1.0)), u);
}

Chip draw_chip(const ChipSettings& c, ChipStream& stream) {
  Chip chip;
  chip.depth_fraction = c.depth_lo + (c.depth_hi - c.depth_lo) * stream.uniform01();
  const double z = 2.0 * stream.uniform01() - 1.0, phi = 2.0 * M_PI * stream.uniform01();
  const double rho = std::sqrt(std::max(0.0, 1.0 - z * z));
  chip.direction = Vec3(rho * std::cos(phi), rho * std::sin(phi), z);
  return chip;
}

int poisson_from_uniform(double mean, double u) {
  if (!(mean > 0.0)) return 0;
  double p = std::exp(-mean), cdf = p;
  int k = 0;
  // The tail beyond mean + 40 sqrt(mean) + 40 has probability far below 2^-53: stop there.
  const int k_max = static_cast<int>(mean + 40.0 * std::sqrt(mean) + 40.0);
  while (u >= cdf && k < k_max) {
    ++k;
    p *= mean / k;
    cdf += p;
  }
  return k;
}

ConvexPolyhedron chip_corners(const ConvexPolyhedron& rock, std::span<const Chip> chips, int* chip_faces) {
  if (chip_faces) *chip_faces = 0;
  if (chips.empty()) return rock;
  const Vec3 c = rock.centroid();
  const double r_eq = rock.r_eq();
  const int nf = rock.num_faces();
  std::vector<Plane> chip_planes;
  chip_planes.reserve(chips.size());
  // One clipper per thread: its buffers only grow, so after the first rock a chip allocates nothing.
  thread_local detail::PolytopeClipper clipper;
  clipper.set_polyhedron(rock);
  const double eps = 1e-13 * rock.length_scale();
  for (const Chip& chip : chips) {
    const Vec3& u = chip.direction;
    // The corner the blow meets: the vertex farthest along u (its support point).
    double support = -std::numeric_limits<double>::infinity();
    for (const Vec3& x : clipper.positions()) support = std::max(support, u.dot(x));
    const double reach = support - u.dot(c);  // > 0: the centroid is inside
    if (!(reach > 0.0)) break;
    const double depth = std::min(chip.depth_fraction * r_eq, 0.5 * reach);
    const Plane plane{u, support - depth};
    const int label = nf + static_cast<int>(chip_planes.size());
    chip_planes.push_back(plane);
    // The plane keeps the centroid (depth <= half the reach), so the rock never empties.
    if (!clipper.clip(plane.n, plane.d, label, eps)) throw GeometryError("chipping emptied a rock (internal)");
  }
  std::vector<Vec3> vertices;
  std::vector<std::vector<int>> faces;
  std::vector<int> labels;
  clipper.extract(vertices, faces, labels);
  std::vector<Plane> planes;
  planes.reserve(labels.size());
  int made = 0;
  for (int l : labels) {
    if (l >= nf) ++made;
    planes.push_back(l < nf ? rock.planes()[l] : chip_planes[l - nf]);
  }
  if (chip_faces) *chip_faces = made;
  return ConvexPolyhedron::from_clipped(std::move(vertices), std::move(faces), std::move(planes));
}

}  // namespace ballast::generate
