// The one configuration layer: checked tables, schemas (read, set by name, echo), the Hummel and
// crush-test configs and scene files, each error naming file:line and what was expected.
#include <catch2/catch.hpp>
#include <filesystem>
#include <fstream>

#include "ballast/sim/scenarios/crush_test.h"
#include "ballast/sim/scenarios/hummel.h"
#include "ballast/sim/scene.h"
#include "ballast/sim/sim_error.h"

using namespace ballast;
using namespace ballast::sim;
namespace fs = std::filesystem;

namespace {

std::string write(const std::string& name, const std::string& text) {
  const fs::path dir = fs::temp_directory_path() / ("ballast_config_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const std::string path = (dir / name).string();
  std::ofstream(path) << text;
  return path;
}

}  // namespace

TEST_CASE("a [hummel] config sets device, press, materials, pair law and mechanism keys", "[sim][config]") {
  const std::string path = write("good.toml",
                                 "[hummel]\n"
                                 "plate_speed_m_s = 0.1\n"
                                 "peak_forces_N = [30000, 50000]\n"
                                 "tube_segments = 12\n"
                                 "frame_stiffness_N_m = 2e7\n"
                                 "hold_s = 0.05\n"
                                 "rock_steel_friction_deg = 15\n"
                                 "crush_criterion = \"weibull\"\n"
                                 "weibull_m = 6\n"
                                 "normal_law = \"elastoplastic\"\n"
                                 "unloading_stiffness_ratio = 3\n");
  HummelSettings s;
  read_hummel_config(path, s);
  CHECK(s.plate_speed_m_s == 0.1);
  CHECK(s.peak_forces_N == std::vector<double>{30000, 50000});
  CHECK(s.tube_segments == 12);
  CHECK(s.frame_stiffness_N_m == 2e7);
  CHECK(s.hold_s == 0.05);
  CHECK(s.rock_steel_friction_deg == 15.0);
  CHECK_FALSE(s.rock_steel_kv_N_m3.has_value());
  CHECK(s.mechanisms.crush_criterion == "weibull");
  CHECK(s.mechanisms.params.at("weibull_m") == 6.0);
  CHECK(s.mechanisms.normal_law == "elastoplastic");
  CHECK(s.mechanisms.params.at("unloading_stiffness_ratio") == 3.0);
  CHECK_NOTHROW(validate(s));
  // The echo holds every key, the chosen mechanisms with their parameters, nothing of the others.
  const nlohmann::json j = to_json(s);
  CHECK(j["frame_stiffness_N_m"] == 2e7);
  CHECK(j["rock_steel_friction_deg"] == 15.0);
  CHECK(j["rock_steel_kv_N_m3"].is_null());
  CHECK(j["mechanisms"]["crush_criterion"] == "weibull");
  CHECK(j["mechanisms"]["parameters"]["weibull_m"] == 6.0);
  CHECK(j["mechanisms"]["parameters"]["unloading_stiffness_ratio"] == 3.0);
  CHECK_FALSE(j["mechanisms"]["parameters"].contains("f0_Pa_m"));
  CHECK_FALSE(j["mechanisms"]["parameters"].contains("rolling_friction"));
}

TEST_CASE("config errors name the file, the line, the key and what was expected", "[sim][config]") {
  auto fails = [](const std::string& text, const std::string& expect) {
    HummelSettings s;
    const std::string path = write("bad.toml", text);
    CHECK_THROWS_WITH(read_hummel_config(path, s), Catch::Contains(expect));
    CHECK_THROWS_AS(read_hummel_config(path, s), InputError);
  };
  fails("[hummel]\nplate_speed_m_s = 0.1\nplate_sped = 2\n", "bad.toml:3: hummel.plate_sped: unknown key");
  fails("[hummel]\nplate_speed_m_s = \"fast\"\n", "bad.toml:2: hummel.plate_speed_m_s: expected a number in m/s");
  fails("[hummel]\nplate_speed_m_s = -1\n", "bad.toml:2: hummel.plate_speed_m_s: expected a number > 0 m/s, got -1");
  fails("[hummel]\ntube_segments = 2\n", "bad.toml:2: hummel.tube_segments: expected an integer from 3 to 360, got 2");
  fails("[hummel]\ntube_segments = 2.5\n", "hummel.tube_segments: expected an integer");
  fails("[hummel]\ncrush_criterion = \"weibul\"\n", "bad.toml:2: hummel.crush_criterion: expected one of seed | weibull");
  fails("[hummel]\nweibull_m = 5\n", "weibull_m: set, but it belongs to crush_criterion = \"weibull\"");
  fails("[hummel]\nunloading_stiffness_ratio = 0.5\n", "hummel.unloading_stiffness_ratio: expected a number in [1, 1000], got 0.5");
  fails("[hummel]\npeak_forces_N = [30000, -5]\n", "hummel.peak_forces_N: expected a list of numbers");
  fails("[hummel]\nrock_steel_friction_deg = 95\n", "hummel.rock_steel_friction_deg: expected a number in [0, 90) degrees, got 95");
  fails("[hummel\n", "bad.toml:1:");
  fails("[crush_test]\nx = 1\n", "bad.toml:1: crush_test: unknown section (expected hummel");
  HummelSettings s;
  CHECK_THROWS_WITH(read_hummel_config(fs::temp_directory_path().string(), s), Catch::Contains("not a regular file"));
}

TEST_CASE("a schema sets numeric keys by name with their ranges (the calibration's free parameters)", "[sim][config]") {
  HummelSettings s;
  const config::Schema schema = hummel_schema(s);
  schema.set("rock_kv_N_m3", 3e11);
  schema.set("rock_friction_deg", 25.0);
  schema.set("f0_Pa_m", 5e4);
  schema.set("rock_steel_friction_deg", 12.0);
  CHECK(s.rock.kv_N_m3 == 3e11);
  CHECK(s.rock.friction_deg == 25.0);
  CHECK(s.mechanisms.params.at("f0_Pa_m") == 5e4);
  CHECK(s.mechanisms.given.count("f0_Pa_m") == 1);
  CHECK(s.rock_steel_friction_deg == 12.0);
  CHECK(schema.get("rock_kv_N_m3") == 3e11);
  CHECK_THROWS_WITH(schema.set("rock_kv_N_m3", -1.0), Catch::Contains("hummel.rock_kv_N_m3: expected a number > 0"));
  CHECK_THROWS_WITH(schema.set("nope", 1.0), Catch::Contains("hummel.nope: unknown key"));
  CHECK_THROWS_WITH(schema.set("crush_criterion", 1.0), Catch::Contains("not a numeric setting"));
  CHECK(schema.numeric("frame_stiffness_N_m"));
  CHECK_FALSE(schema.numeric("normal_law"));
}

TEST_CASE("a [crush_test] config, and its keys' defaults are the settings' defaults", "[sim][config]") {
  const std::string path = write("crush.toml", "[crush_test]\nmax_force_N = 2000\nhold_s = 0.1\ncrush_criterion = \"mohr-coulomb\"\nmc_phi_deg = 35\n");
  CrushTestSettings s;
  read_crush_test_config(path, s);
  CHECK(s.max_force_N == 2000.0);
  CHECK(s.mechanisms.crush_criterion == "mohr-coulomb");
  CHECK(s.mechanisms.params.at("mc_phi_deg") == 35.0);
  CrushTestSettings d;
  const auto docs = crush_test_schema(d).docs();
  bool found = false;
  for (const auto& k : docs)
    if (k.key == "plate_speed_m_s") {
      found = true;
      CHECK(k.default_value == "0.05");
      CHECK(k.unit == "m/s");
    }
  CHECK(found);
}

TEST_CASE("scene files: mechanisms, a zero time step refused, unknown sections and keys with their line", "[sim][config]") {
  const std::string rocks = write("rock.off", "OFF\n8 6 0\n0 0 0\n0.01 0 0\n0.01 0.01 0\n0 0.01 0\n0 0 0.01\n0.01 0 0.01\n0.01 0.01 0.01\n0 0.01 0.01\n"
                                              "4 0 3 2 1\n4 4 5 6 7\n4 0 1 5 4\n4 1 2 6 5\n4 2 3 7 6\n4 3 0 4 7\n");
  const std::string base = "[run]\nsteps = 10\n[[material]]\nname = \"rock\"\n[[bodies]]\nfile = \"" + rocks + "\"\nmaterial = \"rock\"\n";
  const Scene sc = read_scene(write("ok.toml", base + "[mechanisms]\nnormal_law = \"elastoplastic\"\ncrushing = true\n"));
  CHECK(sc.mechanisms.normal_law == "elastoplastic");
  CHECK(sc.mechanisms.crushing);
  CHECK(sc.world.contact_model.normal_name == "elastoplastic");
  CHECK(sc.echo["mechanisms"]["normal_law"] == "elastoplastic");
  CHECK(sc.echo["engine"]["dt"].is_null());
  CHECK_THROWS_WITH(read_scene(write("dt.toml", "[engine]\ndt = 0.0\n" + base)), Catch::Contains("dt.toml:2: engine.dt: expected a number > 0 s, got 0"));
  CHECK_THROWS_WITH(read_scene(write("sec.toml", base + "[mechanism]\nx = 1\n")), Catch::Contains("mechanism: unknown section"));
  CHECK_THROWS_WITH(read_scene(write("mk.toml", base + "[mechanisms]\nrolling_friction = 0.1\n")),
                    Catch::Contains("rolling_friction: set, but it belongs to rolling_law = \"elastic-plastic\""));
  CHECK_THROWS_WITH(read_scene(write("end.toml", "[[material]]\nname = \"rock\"\n[[bodies]]\nfile = \"" + rocks + "\"\nmaterial = \"rock\"\n")),
                    Catch::Contains("give an end condition"));
}
