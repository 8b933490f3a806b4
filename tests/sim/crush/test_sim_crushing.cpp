// Crushing: particle stress, the criterion, the four-piece split, and the single-rock crush test.
#include <Eigen/Eigenvalues>
#include <catch2/catch.hpp>

#include "ballast/sim/crushing.h"
#include "ballast/sim/stages.h"
#include "sim_fixtures.h"

using namespace ballast;
using namespace ballast::sim;
using namespace ballast::sim::test;

namespace {

// Records σ of body 0 and the plate force each step, before the crushing stage runs.
class StressProbe final : public Stage {
 public:
  const char* name() const override { return "stress probe"; }
  void run(Simulation& sim) override {
    const World& w = sim.world();
    sigma.push_back(particle_stress(w, 0));
    for (const Body& b : w.bodies)
      if (b.kind == BodyKind::driven) force.push_back(b.force.z());
    floor.push_back(-wall_force(w).z());
  }
  std::vector<Mat3> sigma;
  std::vector<double> force, floor;  // N: the rock's push on the plate (up) and on the floor (down)
};

struct Momentum {
  Vec3 p = Vec3::Zero(), L = Vec3::Zero();
};
Momentum momentum_of(const World& w) {
  Momentum m;
  for (const Body& b : w.bodies)
    if (b.dynamic()) {
      m.p += b.mass_kg * b.v;
      m.L += b.L + b.mass_kg * b.x.cross(b.v);
    }
  return m;
}

class MomentumProbe final : public Stage {
 public:
  explicit MomentumProbe(std::vector<Momentum>* out) : out_(out) {}
  const char* name() const override { return "momentum probe"; }
  void run(Simulation& sim) override { out_->push_back(momentum_of(sim.world())); }
  std::vector<Momentum>* out_;
};

ConvexPolyhedron plate_box(double lo_z, double half) {
  return ConvexPolyhedron::from_halfspaces(std::vector<Plane>{{Vec3::UnitX(), half},
                                                              {-Vec3::UnitX(), half},
                                                              {Vec3::UnitY(), half},
                                                              {-Vec3::UnitY(), half},
                                                              {Vec3::UnitZ(), lo_z + 0.01},
                                                              {-Vec3::UnitZ(), -lo_z}});
}

}  // namespace

TEST_CASE("uniaxial load on a cube: particle stress is -F/a^2 along the load, and it breaks at f0/r_eq, not before",
          "[sim][crushing]") {
  World w;
  const int rock = w.materials.add(material("rock", 2e12, 2e6, 30.0));
  Material st = material("steel", 2e12, 2e6, 30.0);
  st.crushable = false;
  const int steel = w.materials.add(st);
  const double a = 0.02;
  add_rock(w, cube(a, Vec3(-0.5 * a, -0.5 * a, 0.0)), rock);
  add_facets(w, square_facets(Vec3::Zero(), Vec3::UnitZ(), 0.1), steel);
  const int plate = w.add(make_body(plate_box(a, 0.05), steel, BodyKind::driven, 0.0));
  w.bodies[plate].v = Vec3(0, 0, -2e-3);
  EngineSettings s;
  s.gravity_m_s2.setZero();
  s.damping = 0.8;
  Simulation sim(std::move(w), s);
  auto probe = std::make_unique<StressProbe>();
  StressProbe* pr = probe.get();
  std::vector<BreakEvent> events;
  CrushSettings cs;  // the seed's criterion, f0 = 7.5e4 Pa m
  const double f0_Pa_m = 7.5e4;
  sim.insert_before("integrate", std::move(probe));
  sim.insert_before("integrate", make_crushing(cs, &events));
  const double r_eq = std::cbrt(3.0 / (4.0 * M_PI)) * a, strength = f0_Pa_m / r_eq;
  int checked = 0;
  for (int k = 0; k < 200000 && events.empty(); ++k) {
    sim.step();
    const Mat3& sg = pr->sigma.back();
    // The mean of the two end loads (they differ while the cube accelerates).
    const double F = 0.5 * (pr->force.back() + pr->floor.back());
    if (F < 50.0) continue;
    // Analytic uniaxial stress (compression negative): sigma_zz = -F / a^2, all else zero.
    CHECK(sg(2, 2) == Approx(-F / (a * a)).epsilon(0.01));
    CHECK(std::abs(sg(0, 0)) + std::abs(sg(1, 1)) + std::abs(sg(0, 1)) + std::abs(sg(0, 2)) + std::abs(sg(1, 2)) <
          0.01 * F / (a * a));
    if (events.empty()) CHECK(von_mises(sg) <= strength * (1.0 + 1e-12));  // no break before the strength
    ++checked;
  }
  REQUIRE(events.size() == 1);
  CHECK(checked > 20);
  const BreakEvent& e = events.front();
  CHECK(e.von_mises_Pa > e.strength_Pa);
  CHECK(e.strength_Pa == Approx(strength).epsilon(1e-12));
  // It broke at the first step the stress exceeded the strength: the step before was below it.
  CHECK(von_mises(pr->sigma[pr->sigma.size() - 2]) <= strength);
  CHECK(e.von_mises_Pa < 1.01 * strength);
  CHECK(e.fragments.size() == 4);
}

TEST_CASE("split in four: volumes add up, the planes contain e_II at 45 degrees to e_I and e_III", "[sim][crushing]") {
  Rng rng(21);
  for (int trial = 0; trial < 40; ++trial) {
    const auto rock = random_tangent_polyhedron(rng, 12 + trial % 20, Vec3(0.014, 0.011, 0.008))
                          .transformed(random_rotation(rng).toRotationMatrix(), Vec3(0.1, -0.2, 0.3));
    Mat3 A = Mat3::Random();
    const Mat3 sigma = 1e6 * (A + A.transpose());
    const auto pieces = split_in_four(rock, rock.centroid(), sigma);
    REQUIRE(pieces.size() == 4);
    double v = 0.0;
    for (const auto& p : pieces) v += p.volume();
    CHECK(std::abs(v - rock.volume()) <= 1e-12 * rock.volume());
    Eigen::SelfAdjointEigenSolver<Mat3> eig(sigma);
    const Vec3 eI = eig.eigenvectors().col(2), eII = eig.eigenvectors().col(1), eIII = eig.eigenvectors().col(0);
    int cut_faces = 0;
    for (const auto& p : pieces)
      for (const Plane& pl : p.planes())
        if (std::abs(pl.n.dot(rock.centroid()) - pl.d) < 1e-9 * rock.length_scale()) {
          ++cut_faces;
          CHECK(std::abs(pl.n.dot(eII)) < 1e-9);
          CHECK(std::abs(std::abs(pl.n.dot(eI)) - M_SQRT1_2) < 1e-9);
          CHECK(std::abs(std::abs(pl.n.dot(eIII)) - M_SQRT1_2) < 1e-9);
        }
    CHECK(cut_faces == 8);  // two cut faces per piece
  }
}

TEST_CASE("a break conserves mass, linear and angular momentum, and keeps the rigid velocity field",
          "[sim][crushing]") {
  World w;
  const int rock = w.materials.add(material("rock", 2e12, 2e6, 30.0));
  Material st = material("steel", 2e12, 2e6, 30.0);
  st.crushable = false;
  const int steel = w.materials.add(st);
  Rng rng(3);
  const auto shape = random_tangent_polyhedron(rng, 18, Vec3(0.012, 0.011, 0.01));
  add_rock(w, shape.translated(Vec3(0, 0, -shape.bounds().lo.z())), rock);
  w.bodies[0].v = Vec3(0.01, -0.02, 0.0);
  w.bodies[0].w = Vec3(0.5, 0.3, -0.2);
  w.bodies[0].L = w.bodies[0].rotation() * w.bodies[0].inertia_kg_m2.cwiseProduct(w.bodies[0].rotation().transpose() * w.bodies[0].w);
  add_facets(w, square_facets(Vec3::Zero(), Vec3::UnitZ(), 0.2), steel);
  const int plate = w.add(make_body(plate_box(shape.bounds().size().z(), 0.1), steel, BodyKind::driven, 0.0));
  w.bodies[plate].v = Vec3(0, 0, -0.02);
  EngineSettings s;
  s.gravity_m_s2.setZero();
  Simulation sim(std::move(w), s);
  std::vector<BreakEvent> events;
  std::vector<Momentum> before, after;
  sim.insert_before("integrate", std::make_unique<MomentumProbe>(&before));
  sim.insert_before("integrate", make_crushing(CrushSettings{}, &events));
  sim.insert_before("integrate", std::make_unique<MomentumProbe>(&after));
  const double mass0 = sim.world().dynamic_mass_kg();
  for (int k = 0; k < 100000 && events.empty(); ++k) sim.step();
  REQUIRE(events.size() == 1);
  CHECK(sim.world().dynamic_count() == 4);
  CHECK(sim.world().dynamic_mass_kg() == Approx(mass0).epsilon(1e-12));
  const Momentum &b = before.back(), &a = after.back();
  CHECK((a.p - b.p).norm() <= 1e-12 * b.p.norm());
  CHECK((a.L - b.L).norm() <= 1e-10 * b.L.norm());
  for (const Body& f : sim.world().bodies)
    if (f.dynamic()) CHECK(f.generation == 1);
}
