// Checkpoint and restart; the same pack read from Yade's text format and from the native format.
#include <catch2/catch.hpp>
#include <filesystem>
#include <omp.h>

#include "ballast/shape/io/atomic_file.h"
#include "ballast/shape/io/shape_set.h"
#include "ballast/sim/checkpoint.h"
#include "ballast/sim/sim_error.h"
#include "sim_fixtures.h"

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

}  // namespace

TEST_CASE("restart from a checkpoint reproduces the uninterrupted run bit for bit", "[sim][checkpoint]") {
  omp_set_num_threads(1);
  const fs::path dir = temp_dir("restart");
  Simulation whole(box_pack(), settling());
  for (int k = 0; k < 700; ++k) {
    whole.step();
    if (k == 349) write_checkpoint(whole.world(), (dir / "mid.bin").string());
  }
  Simulation resumed(read_checkpoint((dir / "mid.bin").string()), settling());
  REQUIRE(resumed.world().step == 350);
  for (int k = 350; k < 700; ++k) resumed.step();
  CHECK(state_of(resumed.world()) == state_of(whole.world()));
  CHECK(resumed.world().energy.friction_J == whole.world().energy.friction_J);
  CHECK(resumed.real_contacts() == whole.real_contacts());
  omp_set_num_threads(omp_get_num_procs());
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
  const std::string pack = std::string(BALLAST_SHARED_DIR) + "/peers/pack_hummel_yade.txt";
  if (!fs::exists(pack)) {
    WARN("skipped: " << pack << " is absent");
    return;
  }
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
