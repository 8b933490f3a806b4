// The broad phase ("detect contacts"): on random packs its candidate pairs hold every pair a
// brute-force all-pairs check finds overlapping, after moves below and above the Verlet margin and
// after bodies are added and removed; contact states follow their pair by body id; the per-body
// contact lists index the contacts correctly; the margin changes no result.
#include <catch2/catch.hpp>
#include <set>

#include "ballast/sim/stages.h"
#include "pressed_pack.h"
#include "sim_fixtures.h"

using namespace ballast;
using namespace ballast::sim;
using namespace ballast::sim::test;

namespace {

using Pair = std::pair<std::int64_t, std::int64_t>;  // body ids, smaller first

Pair ids(std::int64_t a, std::int64_t b) { return {std::min(a, b), std::max(a, b)}; }

// 150 random rocks of 6 to 14 mm scattered (overlapping freely) in an 80 mm box, five of them four
// times larger (the grid's cells are sized by the largest rock, so cells hold many small ones), a floor
// of two facets and a driven plate (non-dynamic bodies take the broad phase's path for large bodies).
World scattered_pack(std::uint64_t seed) {
  World w;
  const int rock = w.materials.add(material("rock", 1e9, 4e5, 30.0));
  add_facets(w, square_facets(Vec3::Zero(), Vec3::UnitZ(), 0.2), rock);
  Rng rng(seed);
  auto random_point = [&](double lo_z) {
    return Vec3(0.08 * (uniform01_vec3(rng) - Vec3(0.5, 0.5, 0.0)) + Vec3(0, 0, lo_z));
  };
  for (int k = 0; k < 150; ++k) {
    const double size = (k % 30 == 0 ? 4.0 : 1.0) * (0.003 + 0.004 * uniform01(rng));
    const auto p = random_tangent_polyhedron(rng, 8 + k % 7, Vec3(size, 0.8 * size, 0.6 * size));
    add_rock(w, p.transformed(random_rotation(rng).toRotationMatrix(), random_point(0.0)), rock);
  }
  const int plate = w.add(make_body(box(0.05, 0.05, 0.01, Vec3(-0.025, -0.025, 0.075)), rock, BodyKind::driven, 0.0));
  w.bodies[plate].v = Vec3(0, 0, -0.1);
  return w;
}

// Pairs a brute-force all-pairs check finds: boxes overlapping (what any later overlap needs), and
// the exact overlaps among them. Fixed and driven bodies never pair with each other.
struct Brute {
  std::set<Pair> boxes, exact;
};

Brute brute_force(const World& w) {
  Brute out;
  Overlap ov;
  for (std::size_t i = 0; i < w.bodies.size(); ++i)
    for (std::size_t j = i + 1; j < w.bodies.size(); ++j) {
      if (!w.bodies[i].dynamic() && !w.bodies[j].dynamic()) continue;
      if (!w.placements[i].bounds.overlaps(w.placements[j].bounds)) continue;
      const Pair p = ids(w.bodies[i].id, w.bodies[j].id);
      out.boxes.insert(p);
      if (intersect(w.placements[i].view(*w.bodies[i].shape), w.placements[j].view(*w.bodies[j].shape), ov) &&
          ov.volume > 0.0)
        out.exact.insert(p);
    }
  return out;
}

std::set<Pair> candidates(const World& w) {
  std::set<Pair> out;
  for (const Contact& c : w.contacts) out.insert(ids(c.id_a, c.id_b));
  return out;
}

std::vector<Pair> missing(const std::set<Pair>& wanted, const std::set<Pair>& have) {
  std::vector<Pair> out;
  for (const Pair& p : wanted)
    if (!have.count(p)) out.push_back(p);
  return out;
}

// The contact list's own invariants: sorted unique pairs a < b of the current bodies (with their
// ids), and per body the list of its contacts in ascending order, each exactly once.
void check_lists(const World& w) {
  const int n = static_cast<int>(w.bodies.size());
  REQUIRE(static_cast<int>(w.contact_start.size()) == n + 1);
  for (std::size_t k = 0; k < w.contacts.size(); ++k) {
    const Contact& c = w.contacts[k];
    REQUIRE((c.a >= 0 && c.a < c.b && c.b < n));
    CHECK(w.bodies[c.a].id == c.id_a);
    CHECK(w.bodies[c.b].id == c.id_b);
    if (k > 0) CHECK(std::pair(w.contacts[k - 1].a, w.contacts[k - 1].b) < std::pair(c.a, c.b));
  }
  std::vector<int> seen(w.contacts.size(), 0);
  for (int i = 0; i < n; ++i)
    for (int r = w.contact_start[i]; r < w.contact_start[i + 1]; ++r) {
      const int k = w.contact_refs[r] >> 1;
      const Contact& c = w.contacts[k];
      CHECK((w.contact_refs[r] & 1 ? c.b : c.a) == i);
      if (r > w.contact_start[i]) CHECK((w.contact_refs[r - 1] >> 1) < k);
      ++seen[k];
    }
  CHECK(std::all_of(seen.begin(), seen.end(), [](int s) { return s == 2; }));
  std::vector<int> order = w.contact_order;
  std::sort(order.begin(), order.end());
  for (std::size_t k = 0; k < order.size(); ++k) CHECK(order[k] == static_cast<int>(k));
  CHECK(order.size() == w.contacts.size());
}

void run_broad_phase(Simulation& sim) { sim.find_stage("detect contacts")->run(sim); }

// Moves every body that moves by `distance_m` in a random direction and turns it by `angle_rad`
// about a random axis, from where it is now.
void move_all(World& w, Rng& rng, double distance_m, double angle_rad) {
  for (std::size_t i = 0; i < w.bodies.size(); ++i) {
    Body& b = w.bodies[i];
    if (!b.moves()) continue;
    const Vec3 d = random_rotation(rng) * Vec3::UnitX();
    b.x += distance_m * d;
    b.q = (Quat(Eigen::AngleAxisd(angle_rad, random_rotation(rng) * Vec3::UnitX())) * b.q).normalized();
    w.placements[i].update(b);
  }
}

}  // namespace

TEST_CASE("the candidate pairs hold every pair whose boxes overlap, on random packs", "[sim][broad]") {
  for (std::uint64_t seed : {1, 2, 3}) {
    Simulation sim(scattered_pack(seed), EngineSettings{});
    run_broad_phase(sim);
    const World& w = sim.world();
    const Brute brute = brute_force(w);
    INFO("seed " << seed << ": " << brute.boxes.size() << " box pairs, " << brute.exact.size() << " overlapping");
    REQUIRE(brute.exact.size() > 50);  // a crowded pack: the check has something to find
    CHECK(missing(brute.boxes, candidates(w)).empty());
    CHECK(missing(brute.exact, candidates(w)).empty());
    check_lists(w);
  }
}

TEST_CASE("between rebuilds, moves below half the Verlet margin keep the list complete, and larger ones rebuild it",
          "[sim][broad]") {
  Simulation sim(scattered_pack(4), EngineSettings{});
  World& w = sim.world();
  run_broad_phase(sim);
  const double margin = sim.settings().verlet_margin_rel * w.min_dynamic_r_eq();
  Rng rng(99);
  const std::vector<Contact> built = w.contacts;
  // Six moves of 0.07 margins each: 0.42 of a margin in all, below the half margin that triggers a
  // rebuild (if the moves happened to be aligned; random ones add up to less). The list stays the
  // one built at the start, and still holds every pair that now overlaps.
  for (int round = 0; round < 6; ++round) {
    move_all(w, rng, 0.07 * margin, 0.0);
    run_broad_phase(sim);
    INFO("small move " << round);
    REQUIRE(w.contacts.size() == built.size());
    for (std::size_t k = 0; k < built.size(); ++k)
      CHECK(std::pair(w.contacts[k].id_a, w.contacts[k].id_b) == std::pair(built[k].id_a, built[k].id_b));
    const Brute brute = brute_force(w);
    CHECK(missing(brute.boxes, candidates(w)).empty());
  }
  // Moves of several margins and turns of a few degrees: each one rebuilds, and the list is complete.
  for (int round = 0; round < 5; ++round) {
    move_all(w, rng, 3.0 * margin, 0.05);
    run_broad_phase(sim);
    INFO("large move " << round);
    const Brute brute = brute_force(w);
    CHECK(missing(brute.boxes, candidates(w)).empty());
    CHECK(missing(brute.exact, candidates(w)).empty());
    check_lists(w);
  }
}

TEST_CASE("after bodies are removed and added the list is rebuilt, and contact states follow their pair by body id",
          "[sim][broad]") {
  Simulation sim(scattered_pack(5), EngineSettings{});
  World& w = sim.world();
  run_broad_phase(sim);
  // Mark every contact with its pair: a normal and a force that encode the two ids.
  auto tag = [](std::int64_t a, std::int64_t b) {
    return 1000.0 * static_cast<double>(std::min(a, b)) + std::max(a, b);
  };
  std::set<Pair> before;
  for (Contact& c : w.contacts) {
    c.state.normal = Vec3::UnitZ();
    c.state.normal_force_N = tag(c.id_a, c.id_b);
    c.state.shear_N = Vec3(static_cast<double>(c.id_a), static_cast<double>(c.id_b), 0.0);
    before.insert(ids(c.id_a, c.id_b));
  }
  // Remove every seventh rock (the indices of all later bodies shift) and add eight rocks among the rest.
  std::set<std::int64_t> removed;
  int k = 0;
  for (const Body& b : w.bodies)
    if (b.dynamic() && k++ % 7 == 0) removed.insert(b.id);
  CHECK(w.remove_if([&](const Body& b) { return removed.count(b.id) > 0; }) == static_cast<int>(removed.size()));
  Rng rng(17);
  std::set<std::int64_t> added;
  for (int a = 0; a < 8; ++a) {
    const auto p = random_tangent_polyhedron(rng, 12, Vec3(0.005, 0.004, 0.003));
    const Vec3 at = 0.06 * (uniform01_vec3(rng) - Vec3(0.5, 0.5, 0.0)) + Vec3(0, 0, 0.01);
    added.insert(w.bodies[add_rock(w, p.translated(at))].id);
  }
  run_broad_phase(sim);
  check_lists(w);
  const Brute brute = brute_force(w);
  CHECK(missing(brute.boxes, candidates(w)).empty());
  int carried = 0, fresh = 0;
  for (const Contact& c : w.contacts) {
    INFO("pair " << c.id_a << "-" << c.id_b);
    CHECK_FALSE(removed.count(c.id_a));
    CHECK_FALSE(removed.count(c.id_b));
    if (before.count(ids(c.id_a, c.id_b))) {
      ++carried;
      CHECK(c.state.normal == Vec3::UnitZ());
      CHECK(c.state.normal_force_N == tag(c.id_a, c.id_b));
      // Stored for (id_a, id_b) as it was then; a and b keep their order since ids grow with index.
      CHECK(c.state.shear_N == Vec3(static_cast<double>(c.id_a), static_cast<double>(c.id_b), 0.0));
    } else {
      ++fresh;
      CHECK(c.state.normal == Vec3::Zero());
      CHECK(c.state.normal_force_N == 0.0);
    }
  }
  CHECK(carried > 50);
  int with_added = 0;
  for (const Contact& c : w.contacts) with_added += added.count(c.id_a) + added.count(c.id_b) > 0;
  CHECK(with_added > 0);
  CHECK(fresh >= with_added);
}

// The margin decides how often the candidate list is rebuilt and how many pairs it holds, never a
// result: candidates that do not touch add nothing, and every sum runs over the real contacts in the
// same order. (The Hummel test relies on it: its margin is 0.5 where scenes use 0.1.)
TEST_CASE("the Verlet margin changes no result: a pressed pack that breaks runs bit for bit alike at 0.1, 0.5 and 1",
          "[sim][broad]") {
  struct Run {
    std::vector<double> bodies, contacts, ledger;
    std::vector<std::int64_t> breaks;
    double dt_s = 0.0;
    std::size_t candidates = 0;
  };
  auto run = [](double margin) {
    PressedPack pack = pressed_pack();
    EngineSettings settings = pressing();
    settings.verlet_margin_rel = margin;
    Simulation sim(std::move(pack.world), settings);
    std::vector<BreakEvent> events;
    sim.insert_before("integrate", weak_crushing(&events));
    while (sim.world().step < 650) sim.step();
    return Run{state_of(sim.world()), contact_state_of(sim.world()), ledger_of(sim.world()), break_record(events, 0),
               sim.world().dt_s, sim.world().contacts.size()};
  };
  const Run a = run(0.1);
  REQUIRE(a.breaks.size() > 10);  // rocks broke: fragments were added and the list rebuilt for them
  for (double margin : {0.5, 1.0}) {
    INFO("margin " << margin);
    const Run b = run(margin);
    CHECK(b.candidates > a.candidates);  // the lists differed
    CHECK(b.breaks == a.breaks);
    CHECK(b.dt_s == a.dt_s);
    CHECK(first_difference(b.bodies, a.bodies) == -1);
    CHECK(first_difference(b.contacts, a.contacts) == -1);
    CHECK(first_difference(b.ledger, a.ledger) == -1);
  }
}
