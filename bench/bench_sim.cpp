// Whole-step benchmarks of the DEM engine; prints figures (docs/benchmarks.md), asserts nothing.
//   build/bin/bench_sim            the Yade peer pack (1 thread), scaling 1k..20k, threads 1 vs 2
//   build/bin/bench_sim quick      smaller sizes
// Dense packs: the cells of a hard-core Voronoi tessellation (ratio 0.5; mean r_eq 12 mm), each
// enlarged by 0.3 % about its centroid so that every face neighbour is a real contact with an
// overlap of a fraction of a per cent (about 14 contacts per rock, twice a settled pack's); no
// gravity, damping 0.8, so the contacts persist through the timed steps.
#include <omp.h>

#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>

#include "ballast/shape/generate/nuclei.h"
#include "ballast/shape/generate/voronoi_cells.h"
#include "ballast/shape/random_shapes.h"
#include "ballast/sim/engine.h"
#include "ballast/sim/scene.h"

using namespace ballast;
using namespace ballast::sim;
using Clock = std::chrono::steady_clock;

namespace {

World dense_pack(int count, std::uint64_t seed) {
  World w;
  Material m;
  m.kv_N_m3 = 1e10;
  m.ks_N_m = 4e5;
  w.materials.add(m);
  Rng rng(seed);
  const auto nuclei = generate::sample_hard_core_nuclei(rng, count, 0.5);
  const double unit = std::cbrt(4.0 / 3.0 * M_PI * 0.012 * 0.012 * 0.012);  // m per mean spacing
  generate::for_each_periodic_voronoi_cell(nuclei.points, nuclei.side, [&](const generate::VoronoiCell& c) {
    std::vector<Vec3> v;
    for (const Vec3& p : c.vertices) v.push_back(unit * (c.nucleus + c.centroid + 1.003 * (p - c.centroid)));
    try {
      w.add(make_body(ConvexPolyhedron::from_mesh(v, c.faces), 0, BodyKind::dynamic, m.density_kg_m3));
    } catch (const GeometryError&) {  // a cell with a sliver face (about 1 in 1000) leaves a hole
    }
    return true;
  });
  return w;
}

struct Timing {
  double s_per_step = 0.0;
  double contacts_per_particle = 0.0;
  int particles = 0;
};

Timing time_steps(World w, int threads, int warmup, int steps) {
  omp_set_num_threads(threads);
  EngineSettings s;
  s.gravity_m_s2.setZero();
  s.damping = 0.8;
  s.dt_s = 2e-5;
  s.blowup_factor = 1e30;  // the initial overlaps' elastic energy is not in the ledger's account
  Simulation sim(std::move(w), s);
  for (int k = 0; k < warmup; ++k) sim.step();
  const auto t0 = Clock::now();
  for (int k = 0; k < steps; ++k) sim.step();
  const double wall = std::chrono::duration<double>(Clock::now() - t0).count();
  return {wall / steps, 2.0 * sim.real_contacts() / sim.world().dynamic_count(), sim.world().dynamic_count()};
}

}  // namespace

int main(int argc, char** argv) {
  std::setvbuf(stdout, nullptr, _IOLBF, 0);
  const bool quick = argc > 1 && std::strcmp(argv[1], "quick") == 0;
  const std::string peer = std::string(BALLAST_SOURCE_DIR) + "/sim/scenes/yade-peer-pack.toml";
  if (std::filesystem::exists(std::string(BALLAST_SOURCE_DIR) + "/../shared/peers/pack_hummel_yade.txt")) {
    Scene sc = read_scene(peer);
    omp_set_num_threads(1);
    Simulation sim(std::move(sc.world), sc.engine);
    for (int k = 0; k < 100; ++k) sim.step();
    const int steps = quick ? 500 : 2000;
    const auto t0 = Clock::now();
    for (int k = 0; k < steps; ++k) sim.step();
    const double wall = std::chrono::duration<double>(Clock::now() - t0).count();
    std::fflush(stdout);
    std::printf("Yade peer pack (88 rocks in the decagonal tube, 1 thread): %.0f steps/s, %d real contacts "
                "(Yade 2023.02a: 13.4 steps/s -> %.0fx)\n",
                steps / wall, sim.real_contacts(), steps / wall / 13.4);
  } else {
    std::fflush(stdout);
    std::printf("Yade peer pack: skipped (../shared/peers/pack_hummel_yade.txt absent)\n");
  }

  std::printf("\nScaling, one thread (dense Voronoi packs):\n%10s %14s %18s %14s\n", "particles", "ms/step",
              "us/step/particle", "contacts/rock");
  const std::vector<int> sizes = quick ? std::vector<int>{500, 2000} : std::vector<int>{1000, 5000, 10000, 20000};
  double first = 0.0;
  for (int n : sizes) {
    const Timing t = time_steps(dense_pack(n, 7), 1, 20, quick ? 20 : 50);
    const double per = 1e6 * t.s_per_step / t.particles;
    if (first == 0.0) first = per;
    std::printf("%10d %14.2f %18.2f %14.2f   (%.2fx the smallest)\n", t.particles, 1e3 * t.s_per_step, per,
                t.contacts_per_particle, per / first);
  }

  const int n = quick ? 2000 : 5000;
  const Timing one = time_steps(dense_pack(n, 7), 1, 20, quick ? 20 : 50);
  const Timing two = time_steps(dense_pack(n, 7), 2, 20, quick ? 20 : 50);
  std::printf("\nThreads on %d particles: 1 thread %.2f ms/step, 2 threads %.2f ms/step: speed-up %.2fx\n",
              one.particles, 1e3 * one.s_per_step, 1e3 * two.s_per_step, one.s_per_step / two.s_per_step);
  return 0;
}
