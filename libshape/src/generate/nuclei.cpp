#include "ballast/shape/generate/nuclei.h"

#include <cmath>
#include <string>

#include "ballast/shape/io/number_text.h"

namespace ballast::generate {

Nuclei sample_hard_core_nuclei(Rng& rng, int count, double hard_core_ratio) {
  if (count < 1) throw GeometryError("nuclei: count must be at least 1, got " + std::to_string(count));
  if (!(hard_core_ratio >= 0.0 && hard_core_ratio <= kMaxHardCoreRatio))
    throw GeometryError("hard-core ratio: expected 0 to " + io::exact_decimal(kMaxHardCoreRatio) + ", got " +
                        io::exact_decimal(hard_core_ratio));
  Nuclei out;
  out.side = std::cbrt(static_cast<double>(count));
  out.min_distance = hard_core_ratio;
  out.points.reserve(count);
  const double side = out.side;
  if (hard_core_ratio == 0.0) {
    for (int i = 0; i < count; ++i)
      out.points.push_back(side * uniform01_vec3(rng));
    return out;
  }
  // Grid cells at least as large as the minimum distance (and about one point each, since the mean
  // spacing is 1 >= ratio), so conflicts can only come from the 27 cells around a candidate.
  const int cells = std::max(1, static_cast<int>(std::floor(side)));
  const double cell_size = side / cells;
  std::vector<int> head(static_cast<size_t>(cells) * cells * cells, -1), next;
  next.reserve(count);
  auto cell_of = [&](double x) { return std::min(cells - 1, static_cast<int>(x / cell_size)); };
  auto wrap = [&](int i) { return ((i % cells) + cells) % cells; };
  const double r2 = hard_core_ratio * hard_core_ratio;
  const long max_candidates = 2000L * count + 100000L;
  long candidates = 0;
  int neighbours[27];
  while (static_cast<int>(out.points.size()) < count) {
    if (++candidates > max_candidates)
      throw GeometryError("hard-core ratio " + io::exact_decimal(hard_core_ratio) + ": placed only " +
                          std::to_string(out.points.size()) + " of " + std::to_string(count) +
                          " nuclei (too close to jamming), expected a smaller ratio");
    const Vec3 c = side * uniform01_vec3(rng);
    const int ci = cell_of(c.x()), cj = cell_of(c.y()), ck = cell_of(c.z());
    // Distinct neighbour cells only: with fewer than 3 cells per axis the offsets wrap onto each other.
    int nn = 0;
    for (int di = -1; di <= 1; ++di)
      for (int dj = -1; dj <= 1; ++dj)
        for (int dk = -1; dk <= 1; ++dk) {
          const int id = (wrap(ci + di) * cells + wrap(cj + dj)) * cells + wrap(ck + dk);
          bool seen = false;
          for (int q = 0; q < nn; ++q) seen = seen || neighbours[q] == id;
          if (!seen) neighbours[nn++] = id;
        }
    bool free = true;
    for (int q = 0; q < nn && free; ++q)
      for (int p = head[neighbours[q]]; p >= 0 && free; p = next[p]) {
        Vec3 d = out.points[p] - c;
        for (int a = 0; a < 3; ++a) d[a] -= side * std::round(d[a] / side);  // nearest periodic image
        free = d.squaredNorm() >= r2;
      }
    if (!free) continue;
    const int id = (ci * cells + cj) * cells + ck;
    next.push_back(head[id]);
    head[id] = static_cast<int>(out.points.size());
    out.points.push_back(c);
  }
  return out;
}

}  // namespace ballast::generate
