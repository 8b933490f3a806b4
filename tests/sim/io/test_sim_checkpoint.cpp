// Checkpoint and restart; the same pack read from Yade's text format and from the native format.
#include <catch2/catch.hpp>
#include <filesystem>

#include "ballast/shape/io/atomic_file.h"
#include "ballast/shape/io/shape_set.h"
#include "ballast/sim/checkpoint.h"
#include "ballast/sim/sim_error.h"
#include "pressed_pack.h"
#include "sim_fixtures.h"
#include "test_resources.h"

using namespace ballast;
using namespace ballast::sim;
using namespace ballast::sim::test;
namespace fs = std::filesystem;

namespace {

fs::path temp_dir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("ballast_test_" + name + "_" + std::to_string(::getpid()));
  fs::create_directories(d);
  return d;
}

// Separation speed of a break's fragments: the sum over their pairs of d|x_i - x_j|/dt (m/s).
double separation_speed(const World& w, const std::vector<std::int64_t>& fragments) {
  std::vector<const Body*> f;
  for (const Body& b : w.bodies)
    if (std::find(fragments.begin(), fragments.end(), b.id) != fragments.end()) f.push_back(&b);
  if (f.size() != fragments.size()) return NAN;
  double speed = 0.0;
  for (std::size_t i = 0; i < f.size(); ++i)
    for (std::size_t j = i + 1; j < f.size(); ++j) {
      const Vec3 d = f[i]->x - f[j]->x;
      speed += d.dot(f[i]->v - f[j]->v) / d.norm();
    }
  return speed;
}

int real_contacts_of(const World& w, int body) {
  int n = 0;
  for (const Contact& c : w.contacts) n += c.real && (c.a == body || c.b == body);
  return n;
}

}  // namespace

// Two checkpoints of the pressed pack. "At the first break": written the step a rock breaks, when
// the engine has asked for a time-step check on the next step (the fragments' contacts are stiffer
// than their parent's), a check that in the uninterrupted run reduces the step. "In flight": after the
// step has adapted, a few steps after a break, its four fragments moving apart and the plate pressing.
// (The pieces inherit their parent's overlaps with its neighbours, which first press them together;
// they rebound and fly apart some twenty steps later.)
// The crushing stage is the caller's: each restart inserts its own, with its own event list; the
// plate is a body driven at constant velocity, so the World holds all of its state.
TEST_CASE("restart with contacts, an adapted step, a moving plate and a break in flight continues bit for bit",
          "[sim][checkpoint]") {
  const fs::path dir = temp_dir("restart_pressed");
  const std::string at_break = (dir / "at_break.bin").string(), in_flight = (dir / "in_flight.bin").string();
  PressedPack pack = pressed_pack();
  const int plate = pack.plate;
  Simulation whole(std::move(pack.world), pressing());
  std::vector<BreakEvent> events;
  whole.insert_before("integrate", weak_crushing(&events));
  const double dt0 = whole.world().dt_s;
  const std::int64_t total = 650;
  struct Written {
    std::int64_t step = -1;
    int real_contacts = 0, plate_contacts = 0;
    double dt_s = 0.0, dt_next_s = 0.0;  // the step there, and after the step that follows
    std::int64_t steps_since_break = 0;
    std::vector<std::int64_t> fragments;  // of the latest break
    double separation_m_s = 0.0;
  } first_break, flight;
  auto write = [&](Written& at, const std::string& path) {
    const World& w = whole.world();
    at.step = w.step;
    at.real_contacts = whole.real_contacts();
    at.plate_contacts = real_contacts_of(w, plate);
    at.dt_s = w.dt_s;
    at.fragments = events.back().fragments;
    at.steps_since_break = w.step - (events.back().step + 1);
    at.separation_m_s = separation_speed(w, at.fragments);
    write_checkpoint(w, path);
  };
  while (whole.world().step < total) {
    const std::size_t before = events.size();
    whole.step();
    const World& w = whole.world();
    if (first_break.step < 0 && events.size() > before) write(first_break, at_break);
    if (w.step == first_break.step + 1) first_break.dt_next_s = w.dt_s;
    if (flight.step < 0 && first_break.step > 0 && w.dt_s < dt0) {
      const std::int64_t since = w.step - (events.back().step + 1);
      if (since >= 3 && since <= 50 && separation_speed(w, events.back().fragments) > 0.0) write(flight, in_flight);
    }
  }
  REQUIRE(first_break.step > 0);
  REQUIRE(flight.step > 0);
  bool reduced = false;
  for (const auto& n : whole.notices()) reduced |= n.find("time step reduced") != std::string::npos;
  CHECK(reduced);
  // The check the first break asked for changed the step: a restart that skipped it would differ.
  CHECK(first_break.dt_next_s < first_break.dt_s);

  for (const Written* at : {&first_break, &flight}) {
    const bool in_air = at == &flight;
    INFO((in_air ? "in flight" : "at the first break") << ", step " << at->step);
    World saved = read_checkpoint(in_air ? in_flight : at_break);
    REQUIRE(saved.step == at->step);
    // What the checkpoint holds: contacts with their state, the plate moving and pressing, the
    // break's fragments; in flight also the reduced step and the fragments moving apart.
    int carried = 0;
    for (const Contact& c : saved.contacts) carried += c.state.normal.squaredNorm() > 0.0;
    CHECK(carried == at->real_contacts);
    CHECK(carried > 300);
    CHECK(saved.bodies[plate].kind == BodyKind::driven);
    CHECK(saved.bodies[plate].v.z() == -3.0);
    CHECK(at->plate_contacts > 0);
    CHECK(std::isfinite(at->separation_m_s));  // all four fragments are in the checkpoint
    if (in_air) {
      CHECK(saved.dt_s < dt0);
      CHECK(at->steps_since_break >= 3);
      CHECK(at->separation_m_s > 0.0);
    } else {
      CHECK(at->steps_since_break == 0);
    }
    Simulation resumed(std::move(saved), pressing());
    std::vector<BreakEvent> resumed_events;
    resumed.insert_before("integrate", weak_crushing(&resumed_events));
    while (resumed.world().step < total) resumed.step();
    CHECK(break_record(resumed_events, at->step) == break_record(events, at->step));
    CHECK(resumed.world().dt_s == whole.world().dt_s);
    CHECK(first_difference(state_of(resumed.world()), state_of(whole.world())) == -1);
    CHECK(first_difference(contact_state_of(resumed.world()), contact_state_of(whole.world())) == -1);
    CHECK(first_difference(ledger_of(resumed.world()), ledger_of(whole.world())) == -1);
  }
  fs::remove_all(dir);
}

TEST_CASE("a damaged checkpoint is refused with the reason", "[sim][checkpoint]") {
  const fs::path dir = temp_dir("damaged");
  Simulation sim(box_pack(), settling());
  sim.step();
  const std::string good = (dir / "c.bin").string();
  write_checkpoint(sim.world(), good);
  const std::string bytes = io::read_file(good);
  const std::string cut = (dir / "cut.bin").string(), other = (dir / "other.bin").string();
  io::write_file_atomically(cut, [&](std::ostream& o) { o << bytes.substr(0, bytes.size() / 2); });
  io::write_file_atomically(other, [&](std::ostream& o) { o << "hello"; });
  CHECK_THROWS_WITH(read_checkpoint(cut), Catch::Contains("damaged"));
  CHECK_THROWS_WITH(read_checkpoint(other), Catch::Contains("not a ballast checkpoint"));
  // One flipped bit anywhere is caught by the checksum.
  for (std::size_t at : {std::size_t{40}, bytes.size() / 3, bytes.size() - 20}) {
    std::string flipped = bytes;
    flipped[at] ^= 0x04;
    const std::string path = (dir / "flipped.bin").string();
    io::write_file_atomically(path, [&](std::ostream& o) { o << flipped; });
    CHECK_THROWS_WITH(read_checkpoint(path), Catch::Contains("damaged"));
  }
  // A checkpoint written for one scene is refused by another.
  write_checkpoint(sim.world(), good, "scene-a");
  CHECK_NOTHROW(read_checkpoint(good, "scene-a"));
  CHECK_THROWS_WITH(read_checkpoint(good, "scene-b"), Catch::Contains("belongs to another scene"));
  fs::remove_all(dir);
}

TEST_CASE("the same pack from Yade's text format and the native format gives the same run", "[sim][yade]") {
  const auto pack_path = ballast::test::shared_path("peers/pack_hummel_yade.txt");
  if (!pack_path) return;
  const std::string pack = pack_path->string();
  const fs::path dir = temp_dir("yade");
  const std::string native = (dir / "pack.shapes.json").string();
  io::write_shape_set(io::read_shapes_any(pack), native);
  auto run = [](const std::string& file) {
    World w;
    const int steel = w.materials.add(material("steel", 1e10, 4e5, 30.96));
    add_wall_facets(w, prism_tube_facets(0.075, 1.0, 10), steel, 0.05);
    add_wall_facets(w, prism_cap_facets(0.075, 10, 0.0), steel, 0.05);
    REQUIRE(add_bodies_from_file(w, file, steel, BodyKind::dynamic, Vec3::Zero(), Vec3::Zero(), Vec3::Zero()) == 88);
    EngineSettings s;
    s.dt_s = 5e-5;
    Simulation sim(std::move(w), s);
    for (int k = 0; k < 200; ++k) sim.step();
    return std::pair{state_of(sim.world()), sim.real_contacts()};
  };
  const auto [a, ca] = run(pack);
  const auto [b, cb] = run(native);
  const auto [a2, ca2] = run(pack);
  CHECK(a == a2);
  CHECK(ca == cb);
  CHECK(ca > 88);  // a settled pack: more contacts than rocks
  REQUIRE(a.size() == b.size());
  // Bit for bit: a settling pack is chaotic, so a difference in the last bit of one face plane grows
  // to 1e-4 within these 200 steps; only identical polyhedra give the same run.
  CHECK(a == b);
  fs::remove_all(dir);
}
