// Whole-step benchmarks of the DEM engine; prints figures (docs/benchmarks.md), asserts nothing.
//   build/bin/bench_sim                 the Yade peer pack (1 thread), scaling 1k..20k, threads 1 vs 2
//                                       (BALLAST_YADE_STEPS_PER_S=S adds the ratio to Yade's S steps/s)
//   build/bin/bench_sim quick           smaller sizes
//   build/bin/bench_sim sizes N...      only the scaling table, for these numbers of rocks
#include <omp.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <unordered_map>

#include "ballast/shape/generate/nuclei.h"
#include "ballast/shape/generate/voronoi_cells.h"
#include "ballast/shape/random_shapes.h"
#include "ballast/sim/engine.h"
#include "ballast/sim/scene.h"

using namespace ballast;
using namespace ballast::sim;
using Clock = std::chrono::steady_clock;

namespace {

// Dense packs without a free surface: the cells of a periodic hard-core Voronoi tessellation
// (ratio 0.5; mean r_eq 12 mm), each enlarged by 0.3 % about its centroid so that every face
// neighbour is a real contact with an overlap of a fraction of a per cent. Every periodic image of a
// cell (shifted by the cube's side) whose box reaches a rock's box is placed too, as a fixed body:
// each rock keeps all its face neighbours, so a pack of any size has the coordination of the
// infinite tessellation (about 15.5 contacts per rock) and nothing drifts away. No gravity,
// damping 0.8: the contacts persist through the timed steps. The rocks are stored in random order,
// as a deposited pack's are (a generator's order would be spatial and flatter the caches).
struct Pack {
  World world;
  int rocks = 0, images = 0;
};

Pack dense_pack(int count, std::uint64_t seed) {
  Pack pack;
  World& w = pack.world;
  Material m;
  m.kv_N_m3 = 1e10;
  m.ks_N_m = 4e5;
  w.materials.add(m);
  Rng rng(seed);
  const auto nuclei = generate::sample_hard_core_nuclei(rng, count, 0.5);
  const double unit = std::cbrt(4.0 / 3.0 * M_PI * 0.012 * 0.012 * 0.012);  // m per mean spacing
  struct Cell {
    std::vector<Vec3> vertices;  // enlarged, in the cube's units
    std::vector<std::vector<int>> faces;
    Aabb box;
  };
  std::vector<Cell> cells;
  generate::for_each_periodic_voronoi_cell(nuclei.points, nuclei.side, [&](const generate::VoronoiCell& c) {
    Cell& out = cells.emplace_back();
    for (const Vec3& p : c.vertices)
      out.box.extend(out.vertices.emplace_back(c.nucleus + c.centroid + 1.003 * (p - c.centroid)));
    out.faces = c.faces;
    return true;
  });
  std::shuffle(cells.begin(), cells.end(), rng);
  auto place = [&](const Cell& c, const Vec3& shift, BodyKind kind) {
    std::vector<Vec3> v;
    for (const Vec3& p : c.vertices) v.push_back(unit * (p + shift));
    try {
      w.add(make_body(ConvexPolyhedron::from_mesh(v, c.faces), 0, kind, m.density_kg_m3));
      return true;
    } catch (const GeometryError&) {  // a cell with a sliver face (about 1 in 1000) leaves a hole
      return false;
    }
  };
  for (const Cell& c : cells) pack.rocks += place(c, Vec3::Zero(), BodyKind::dynamic);
  // Images: every shifted copy whose box comes within `reach` of a rock's box (more than the broad
  // phase's Verlet margin, a tenth of the smallest r_eq), found on a grid of the largest reach.
  const double reach = 0.1;
  double h = 2.0 * reach;
  Aabb all;
  for (const Cell& c : cells) {
    h = std::max(h, c.box.size().maxCoeff() + 2.0 * reach);
    all.extend(c.box.lo);
    all.extend(c.box.hi);
  }
  auto grid_key = [&](const Vec3& p) {
    const Eigen::Array3i k = ((p - all.lo) / h).array().floor().cast<int>() + 1;
    return (static_cast<std::int64_t>(k.x()) << 40) | (static_cast<std::int64_t>(k.y()) << 20) | k.z();
  };
  std::unordered_multimap<std::int64_t, int> grid;
  for (int i = 0; i < static_cast<int>(cells.size()); ++i) grid.emplace(grid_key(cells[i].box.lo), i);
  for (const Cell& c : cells)
    for (int dx = -1; dx <= 1; ++dx)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dz = -1; dz <= 1; ++dz) {
          const Vec3 shift = nuclei.side * Vec3(dx, dy, dz);
          if (shift.isZero()) continue;
          const Aabb box{c.box.lo + shift - Vec3::Constant(reach), c.box.hi + shift + Vec3::Constant(reach)};
          if (!box.overlaps(all)) continue;
          bool touches = false;
          for (int ex = -1; ex <= 1 && !touches; ++ex)
            for (int ey = -1; ey <= 1 && !touches; ++ey)
              for (int ez = -1; ez <= 1 && !touches; ++ez) {
                const auto [first, last] = grid.equal_range(grid_key(box.lo + h * Vec3(ex, ey, ez)));
                for (auto it = first; it != last && !touches; ++it) touches = cells[it->second].box.overlaps(box);
              }
          if (touches) pack.images += place(c, shift, BodyKind::fixed);
        }
  return pack;
}

// Real contacts per rock: each contact counts for every rock it touches (an image is no rock).
double contacts_per_rock(const Simulation& sim, int rocks) {
  const World& w = sim.world();
  int ends = 0;
  for (const Contact& c : w.contacts)
    if (c.real) ends += w.bodies[c.a].dynamic() + w.bodies[c.b].dynamic();
  return static_cast<double>(ends) / rocks;
}

struct Timing {
  double s_per_step = 0.0;      // wall-clock time
  double cpu_s_per_step = 0.0;  // the process's CPU time: other jobs on the machine inflate it less
  double contacts_before = 0.0, contacts_after = 0.0;  // per rock, at the start and end of the timed steps
  double real_contacts = 0.0;                          // mean of the start and the end
  int rocks = 0;
};

Timing time_steps(Pack pack, int threads, int warmup, int steps) {
  omp_set_num_threads(threads);
  EngineSettings s;
  s.gravity_m_s2.setZero();
  s.damping = 0.8;
  s.dt_s = 2e-5;
  s.blowup_factor = 1e30;  // the initial overlaps' elastic energy is not in the ledger's account
  Simulation sim(std::move(pack.world), s);
  for (int k = 0; k < warmup; ++k) sim.step();
  Timing t;
  t.rocks = pack.rocks;
  t.contacts_before = contacts_per_rock(sim, pack.rocks);
  t.real_contacts = 0.5 * sim.real_contacts();
  const auto t0 = Clock::now();
  const std::clock_t c0 = std::clock();
  for (int k = 0; k < steps; ++k) sim.step();
  t.cpu_s_per_step = static_cast<double>(std::clock() - c0) / CLOCKS_PER_SEC / steps;
  t.s_per_step = std::chrono::duration<double>(Clock::now() - t0).count() / steps;
  t.contacts_after = contacts_per_rock(sim, pack.rocks);
  t.real_contacts += 0.5 * sim.real_contacts();
  return t;
}

void peer_pack(bool quick) {
  if (!std::filesystem::exists(std::string(BALLAST_SOURCE_DIR) + "/../shared/peers/pack_hummel_yade.txt")) {
    std::printf("Yade peer pack: skipped (../shared/peers/pack_hummel_yade.txt absent)\n");
    return;
  }
  // Yade's figure is an input, not a constant: its steps/s on the same pack and machine, from
  // `yade -n -x -j1 ../shared/peers/yade_hummel.py bench ../shared/peers/pack_hummel_yade.txt STEPS`
  // (the steps_per_s of its RESULT line).
  double yade_steps_per_s = 0.0;
  if (const char* yade = std::getenv("BALLAST_YADE_STEPS_PER_S")) {
    char* end = nullptr;
    yade_steps_per_s = std::strtod(yade, &end);
    if (end == yade || *end != '\0' || !(yade_steps_per_s > 0.0) || !std::isfinite(yade_steps_per_s)) {
      std::fprintf(
          stderr, "bench_sim: BALLAST_YADE_STEPS_PER_S: expected Yade's steps/s (a positive number), got '%s'\n", yade);
      std::exit(2);
    }
  }
  Scene sc = read_scene(std::string(BALLAST_SOURCE_DIR) + "/sim/scenes/yade-peer-pack.toml");
  omp_set_num_threads(1);
  Simulation sim(std::move(sc.world), sc.engine);
  for (int k = 0; k < 100; ++k) sim.step();
  const int steps = quick ? 500 : 2000;
  const auto t0 = Clock::now();
  for (int k = 0; k < steps; ++k) sim.step();
  const double wall = std::chrono::duration<double>(Clock::now() - t0).count();
  std::printf("Yade peer pack (88 rocks in the decagonal tube, 1 thread): %.0f steps/s, %d real contacts\n",
              steps / wall, sim.real_contacts());
  if (yade_steps_per_s > 0.0)
    std::printf("  against Yade's %g steps/s (BALLAST_YADE_STEPS_PER_S): %.0fx\n", yade_steps_per_s,
                steps / wall / yade_steps_per_s);
  else
    std::printf("  (set BALLAST_YADE_STEPS_PER_S to Yade's steps/s on this pack for the ratio)\n");
}

}  // namespace

int main(int argc, char** argv) {
  std::setvbuf(stdout, nullptr, _IOLBF, 0);
  const bool quick = argc > 1 && std::strcmp(argv[1], "quick") == 0;
  const bool sizes_only = argc > 2 && std::strcmp(argv[1], "sizes") == 0;
  const int steps = quick ? 20 : 50;
  std::vector<int> sizes = quick ? std::vector<int>{500, 2000} : std::vector<int>{1000, 5000, 10000, 20000};
  if (sizes_only) {
    sizes.clear();
    for (int k = 2; k < argc; ++k) sizes.push_back(std::atoi(argv[k]));
  } else {
    peer_pack(quick);
  }

  std::printf(
      "\nScaling, one thread (dense Voronoi packs; per particle and per contact in CPU time):\n"
      "%7s %7s %9s %9s %17s %16s %27s\n",
      "rocks", "images", "wall ms", "CPU ms", "us/step/particle", "us/step/contact", "contacts/rock (start, end)");
  double first = 0.0;
  for (int n : sizes) {
    Pack pack = dense_pack(n, 7);
    const int images = pack.images;
    const Timing t = time_steps(std::move(pack), 1, 20, steps);
    const double per = 1e6 * t.cpu_s_per_step / t.rocks;
    if (first == 0.0) first = per;
    std::printf("%7d %7d %9.2f %9.2f %17.2f %16.2f %15.2f %11.2f   (%.2fx the smallest)\n", t.rocks, images,
                1e3 * t.s_per_step, 1e3 * t.cpu_s_per_step, per, 1e6 * t.cpu_s_per_step / t.real_contacts,
                t.contacts_before, t.contacts_after, per / first);
  }
  if (sizes_only) return 0;

  const int n = quick ? 2000 : 5000;
  const Timing one = time_steps(dense_pack(n, 7), 1, 20, steps);
  const Timing two = time_steps(dense_pack(n, 7), 2, 20, steps);
  std::printf("\nThreads on %d rocks: 1 thread %.2f ms/step, 2 threads %.2f ms/step: speed-up %.2fx\n", one.rocks,
              1e3 * one.s_per_step, 1e3 * two.s_per_step, one.s_per_step / two.s_per_step);
  return 0;
}
