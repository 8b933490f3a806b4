// Verlet-list broad phase on a uniform grid. Between rebuilds the candidate list is fixed; the
// narrow phase first compares the current boxes, then computes the overlap.
#include <algorithm>
#include <cmath>
#include <tuple>
#include <unordered_map>

#include "ballast/sim/stages.h"

namespace ballast::sim {
namespace {

// The low 21 bits of x spread to every third bit (bit i to bit 3 i), for 63-bit Morton codes.
std::uint64_t interleave3(int x) {
  std::uint64_t v = static_cast<std::uint32_t>(x) & 0x1fffff;
  v = (v | v << 32) & 0x1f00000000ffffull;
  v = (v | v << 16) & 0x1f0000ff0000ffull;
  v = (v | v << 8) & 0x100f00f00f00f00full;
  v = (v | v << 4) & 0x10c30c30c30c30c3ull;
  v = (v | v << 2) & 0x1249249249249249ull;
  return v;
}

class BroadPhase final : public Stage {
 public:
  const char* name() const override { return "detect contacts"; }

  void run(Simulation& sim) override {
    World& w = sim.world();
    if (version_ != w.topology_version || ref_x_.size() != w.bodies.size() || moved_too_far(w)) rebuild(sim);
  }

 private:
  bool moved_too_far(const World& w) const {
    for (size_t i = 0; i < w.bodies.size(); ++i) {
      const Body& b = w.bodies[i];
      if (!b.moves()) continue;
      const double turn = 2.0 * std::acos(std::min(1.0, std::abs(ref_q_[i].dot(b.q))));
      if ((b.x - ref_x_[i]).norm() + b.shape->circumradius * turn > 0.5 * margin_) return true;
    }
    return false;
  }

  void rebuild(Simulation& sim) {
    World& w = sim.world();
    const int n = static_cast<int>(w.bodies.size());
    margin_ = sim.settings().verlet_margin_rel * w.min_dynamic_r_eq();
    const double half = 0.5 * margin_;

    // Cell size: the largest dynamic box plus the margin; bodies larger than that are "large".
    double cell = 0.0;
    for (int i = 0; i < n; ++i)
      if (w.bodies[i].dynamic()) cell = std::max(cell, w.placements[i].bounds.size().maxCoeff() + margin_);
    std::vector<int> small, large;
    std::vector<char> is_large(n, 0);
    for (int i = 0; i < n; ++i) {
      const bool fits = w.bodies[i].dynamic() && w.placements[i].bounds.size().maxCoeff() + margin_ <= cell;
      (fits ? small : large).push_back(i);
      is_large[i] = !fits;
    }
    auto inflated = [&](int i) {
      Aabb b = w.placements[i].bounds;
      b.lo.array() -= half;
      b.hi.array() += half;
      return b;
    };

    std::vector<std::pair<int, int>> pairs;
    // Morton code of each small body's grid cell (large bodies: last), for the contact law's order.
    std::vector<std::uint64_t> morton(n, ~0ull);
    if (!small.empty()) {
      // Sort the small bodies by cell of their box centre; neighbours are in the 27 adjacent cells.
      struct Entry {
        std::uint64_t key;
        int body;
        int cx, cy, cz;
      };
      std::vector<Entry> entries;
      entries.reserve(small.size());
      const Vec3 origin = [&] {
        Vec3 lo = Vec3::Constant(std::numeric_limits<double>::infinity());
        for (int i : small) lo = lo.cwiseMin(w.placements[i].bounds.lo);
        return Vec3(lo.array() - cell);
      }();
      auto key_of = [](int x, int y, int z) {
        return (static_cast<std::uint64_t>(static_cast<std::uint32_t>(x) & 0x1fffff) << 42) |
               (static_cast<std::uint64_t>(static_cast<std::uint32_t>(y) & 0x1fffff) << 21) |
               static_cast<std::uint64_t>(static_cast<std::uint32_t>(z) & 0x1fffff);
      };
      for (int i : small) {
        const Aabb& b = w.placements[i].bounds;
        const Vec3 c = (0.5 * (b.lo + b.hi) - origin) / cell;
        const int cx = static_cast<int>(std::floor(c.x())), cy = static_cast<int>(std::floor(c.y())),
                  cz = static_cast<int>(std::floor(c.z()));
        entries.push_back({key_of(cx, cy, cz), i, cx, cy, cz});
        morton[i] = interleave3(cx) << 2 | interleave3(cy) << 1 | interleave3(cz);
      }
      std::sort(entries.begin(), entries.end(),
                [](const Entry& a, const Entry& b) { return a.key != b.key ? a.key < b.key : a.body < b.body; });
      std::unordered_map<std::uint64_t, std::pair<int, int>> cells;
      cells.reserve(entries.size());
      for (int k = 0; k < static_cast<int>(entries.size());) {
        int e = k;
        while (e < static_cast<int>(entries.size()) && entries[e].key == entries[k].key) ++e;
        cells[entries[k].key] = {k, e};
        k = e;
      }
      for (const Entry& en : entries) {
        const Aabb bi = inflated(en.body);
        for (int dx = -1; dx <= 1; ++dx)
          for (int dy = -1; dy <= 1; ++dy)
            for (int dz = -1; dz <= 1; ++dz) {
              const auto it = cells.find(key_of(en.cx + dx, en.cy + dy, en.cz + dz));
              if (it == cells.end()) continue;
              for (int k = it->second.first; k < it->second.second; ++k) {
                const int j = entries[k].body;
                if (j <= en.body) continue;
                if (bi.overlaps(inflated(j))) pairs.push_back({en.body, j});
              }
            }
      }
    }
    // Large bodies (walls, plates, oversized rocks) against everything that can move into them.
    for (int i : large) {
      const Aabb bi = inflated(i);
      for (int j = 0; j < n; ++j) {
        if (j == i) continue;
        if (is_large[j] && j < i) continue;  // each large-large pair once
        if (!w.bodies[i].dynamic() && !w.bodies[j].dynamic()) continue;
        if (bi.overlaps(inflated(j))) pairs.push_back({std::min(i, j), std::max(i, j)});
      }
    }
    std::sort(pairs.begin(), pairs.end());
    pairs.erase(std::unique(pairs.begin(), pairs.end()), pairs.end());

    // Carry the state of pairs that persist (by body id: indices may have changed).
    std::unordered_map<std::uint64_t, ContactState> old;
    old.reserve(w.contacts.size());
    for (const Contact& c : w.contacts)
      if (c.state.normal.squaredNorm() > 0.0 || c.state.separating_plane >= 0) old[pair_key(c.id_a, c.id_b)] = c.state;
    std::vector<Contact> contacts(pairs.size());
    for (size_t k = 0; k < pairs.size(); ++k) {
      Contact& c = contacts[k];
      c.a = pairs[k].first;
      c.b = pairs[k].second;
      c.id_a = w.bodies[c.a].id;
      c.id_b = w.bodies[c.b].id;
      const auto it = old.find(pair_key(c.id_a, c.id_b));
      if (it != old.end()) c.state = it->second;
    }
    w.contacts = std::move(contacts);

    // The contact law visits the contacts by the Morton code of the grid cell of whichever of their
    // two bodies comes first in that order, a body's contacts together: consecutive contacts share
    // bodies or touch neighbours, so a body's data is mostly still in the caches when its other
    // contacts come, whereas index order (the input order, unrelated to position) loads it again for
    // nearly every contact. Contacts are independent, so the order changes no result.
    std::vector<std::tuple<std::uint64_t, int, int>> keyed(w.contacts.size());
    for (size_t k = 0; k < keyed.size(); ++k) {
      const Contact& c = w.contacts[k];
      const int first = morton[c.b] < morton[c.a] ? c.b : c.a;
      keyed[k] = {morton[first], first, static_cast<int>(k)};
    }
    std::sort(keyed.begin(), keyed.end());
    w.contact_order.resize(keyed.size());
    for (size_t k = 0; k < keyed.size(); ++k) w.contact_order[k] = std::get<2>(keyed[k]);

    // Per-body contact lists, in contact order (the fixed summation order).
    w.contact_start.assign(n + 1, 0);
    for (const Contact& c : w.contacts) {
      ++w.contact_start[c.a + 1];
      ++w.contact_start[c.b + 1];
    }
    for (int i = 0; i < n; ++i) w.contact_start[i + 1] += w.contact_start[i];
    w.contact_refs.assign(w.contact_start[n], 0);
    std::vector<int> fill(w.contact_start.begin(), w.contact_start.end() - 1);
    for (int k = 0; k < static_cast<int>(w.contacts.size()); ++k) {
      w.contact_refs[fill[w.contacts[k].a]++] = 2 * k;
      w.contact_refs[fill[w.contacts[k].b]++] = 2 * k + 1;
    }

    ref_x_.resize(n);
    ref_q_.resize(n);
    for (int i = 0; i < n; ++i) {
      ref_x_[i] = w.bodies[i].x;
      ref_q_[i] = w.bodies[i].q;
    }
    version_ = w.topology_version;
    ++rebuilds_;
  }

  std::vector<Vec3> ref_x_;
  std::vector<Quat> ref_q_;
  std::uint64_t version_ = ~0ull;
  double margin_ = 0.0;
  long rebuilds_ = 0;
};

}  // namespace

std::unique_ptr<Stage> make_broad_phase() { return std::make_unique<BroadPhase>(); }

}  // namespace ballast::sim
