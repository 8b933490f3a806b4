#include "ballast/sim/scenarios/crush_test.h"

#include <cmath>

#include "ballast/sim/mechanisms/strength_law.h"
#include "ballast/sim/scene.h"
#include "ballast/sim/sim_error.h"
#include "ballast/sim/stages.h"

namespace ballast::sim {
namespace {

ConvexPolyhedron box_at(const Vec3& lo, const Vec3& hi) {
  std::vector<Plane> p{{Vec3::UnitX(), hi.x()},  {-Vec3::UnitX(), -lo.x()}, {Vec3::UnitY(), hi.y()},
                       {-Vec3::UnitY(), -lo.y()}, {Vec3::UnitZ(), hi.z()},  {-Vec3::UnitZ(), -lo.z()}};
  return ConvexPolyhedron::from_halfspaces(p);
}

}  // namespace

void validate(const CrushTestSettings& s) {
  // Bounds a run can end within: a plate at 1e-300 m/s, or loading on to 1e16 m, would never stop.
  if (!(s.plate_speed_m_s >= 1e-4 && s.plate_speed_m_s <= 10.0))
    throw InputError("plate speed: expected a speed from 1e-4 to 10 m/s");
  if (!(s.max_displacement_m >= 0.0 && s.max_displacement_m <= 1.0))
    throw InputError("max displacement: expected a length from 0 to 1 m (0: 60 % of the rock's height)");
  if (!(s.max_force_N >= 0.0 && s.max_force_N <= 1e8)) throw InputError("max force: expected a force from 0 to 1e8 N (0: unused)");
  if (!(s.hold_s >= 0.0)) throw InputError("hold: expected a non-negative time in s");
  if (s.hold_s > 0.0 && !(s.max_force_N > 0.0)) throw InputError("hold: needs a max force to hold");
  if (!(s.damping >= 0.0 && s.damping < 1.0)) throw InputError("damping: expected a factor from 0 to below 1");
  if (s.record_every < 1) throw InputError("record every: expected a positive number of steps");
  if (!(s.frame_stiffness_N_m >= 0.0 && std::isfinite(s.frame_stiffness_N_m)))
    throw InputError("frame_stiffness_N_m: expected a non-negative stiffness in N/m (0: rigid frame)");
  validate_pair_values(s.rock.kv_N_m3, s.rock.ks_N_m, s.rock.friction_deg, "rock");
  validate_pair_values(s.steel.kv_N_m3, s.steel.ks_N_m, s.steel.friction_deg, "plate and base");
  validate(s.mechanisms);
}

config::Schema crush_test_schema(CrushTestSettings& s) {
  using config::Range;
  config::Schema c("crush_test");
  const Range pos = Range::positive(), nonneg = Range::non_negative();
  c.number("plate_speed_m_s", &s.plate_speed_m_s, "m/s", "plate (crosshead) speed", pos)
      .number("max_displacement_m", &s.max_displacement_m, "m", "load until this travel (0: 60 % of the rock's height)", nonneg)
      .number("max_force_N", &s.max_force_N, "N", "... or this force (0: unused)", nonneg)
      .number("hold_s", &s.hold_s, "s", "hold the max force this long before unloading (needs max_force_N)", nonneg)
      .number("damping", &s.damping, "1", "Cundall damping", Range::fraction())
      .number("dt_safety", &s.dt_safety, "1", "fraction of the critical time step used", {0.0, 1.0, true, false})
      .number("settle_s", &s.settle_s, "s", "the rock settles on the base under gravity first", nonneg)
      .number("frame_stiffness_N_m", &s.frame_stiffness_N_m, "N/m", "press frame stiffness in series with the plate (0: rigid)", nonneg)
      .number("rock_density_kg_m3", &s.rock.density_kg_m3, "kg/m^3", "rock density", pos)
      .number("rock_kv_N_m3", &s.rock.kv_N_m3, "N/m^3", "rock's volumetric stiffness (pairs in series)", pos)
      .number("rock_ks_N_m", &s.rock.ks_N_m, "N/m", "rock's shear stiffness", nonneg)
      .number("rock_friction_deg", &s.rock.friction_deg, "degrees", "rock's friction angle", Range::angle())
      .number("steel_kv_N_m3", &s.steel.kv_N_m3, "N/m^3", "plate's and base's volumetric stiffness", pos)
      .number("steel_ks_N_m", &s.steel.ks_N_m, "N/m", "plate's and base's shear stiffness", nonneg)
      .number("steel_friction_deg", &s.steel.friction_deg, "degrees", "plate's and base's friction angle", Range::angle())
      .integer("record_every", &s.record_every, "steps between curve samples", 1, 1000000)
      .mechanisms(&s.mechanisms, false);
  return c;
}

void read_crush_test_config(const std::string& path, CrushTestSettings& s) {
  const toml::table root = config::parse_toml_file(path);
  config::only_sections(root, {"crush_test"}, path, "docs/config.md");
  config::CheckedTable t(config::subtable(root, "crush_test", path), path, "crush_test");
  crush_test_schema(s).read(t);
  t.finish();
}

nlohmann::json to_json(const CrushTestSettings& s) {
  CrushTestSettings copy = s;
  nlohmann::json j = crush_test_schema(copy).echo();
  j["units"] = "SI: m, kg, s, N; angles in degrees";
  j["pair_rule"] = "k in series, smaller friction angle";
  j["press"] = s.frame_stiffness_N_m > 0.0 ? "a spring frame_stiffness_N_m between crosshead and plate; crosshead = plate + F / k"
                                           : "rigid frame: crosshead travel = plate travel";
  return j;
}

CrushTestResult run_crush_test(const ConvexPolyhedron& input, const CrushTestSettings& settings, const Observers& observers) {
  validate(settings);
  CrushTestSettings s = settings;
  s.mechanisms.crushing = true;
  if (s.max_displacement_m == 0.0) s.max_displacement_m = 0.6 * input.bounds().size().z();
  World w;
  const int rock_m = w.materials.add(s.rock, "rock");
  const int steel_m = w.materials.add(s.steel, "steel");
  w.contact_model = make_contact_model(s.mechanisms);
  const Aabb b0 = input.bounds();
  const ConvexPolyhedron rock = input.translated(Vec3(-0.5 * (b0.lo.x() + b0.hi.x()), -0.5 * (b0.lo.y() + b0.hi.y()), -b0.lo.z()));
  const double size = rock.bounds().size().maxCoeff();
  const int rock_index = w.add(make_body(rock, rock_m, BodyKind::dynamic, s.rock.density_kg_m3));
  add_wall_facets(w, square_facets(Vec3::Zero(), Vec3::UnitZ(), 20.0 * size), steel_m, 0.5 * size);
  const double top = rock.bounds().hi.z();
  const int plate = w.add(make_body(box_at(Vec3(-5.0 * size, -5.0 * size, top), Vec3(5.0 * size, 5.0 * size, top + 0.3 * size)),
                                    steel_m, BodyKind::driven, 0.0));
  const std::int64_t plate_id = w.bodies[plate].id;
  EngineSettings es;
  es.damping = s.damping;
  es.dt_safety = s.dt_safety;
  std::vector<BreakEvent> events;
  const CrushSettings crush = make_crush_settings(s.mechanisms);
  CrushTestResult r;
  r.rock_volume_m3 = rock.volume();
  r.rock_r_eq_m = rock.r_eq();
  r.rock_faces = rock.num_faces();
  r.rock_mass_kg = s.rock.density_kg_m3 * rock.volume();
  r.rock_strength_uniaxial_Pa = crush.strength->strength_Pa(w.bodies[rock_index], Mat3(Vec3(0.0, 0.0, -1.0).asDiagonal()));
  r.max_displacement_m = s.max_displacement_m;
  Simulation sim(std::move(w), es);
  sim.insert_before("integrate", make_crushing(crush, &events));
  for (RunObserver* ob : observers) ob->stage(sim, "settle");

  auto plate_body = [&]() -> Body& { return sim.world().bodies[plate]; };
  const double z_start = plate_body().x.z();
  // Settle: the rock comes to rest on the base with the plate held still just above it.
  plate_body().x.z() += 0.02 * size;
  sim.world().placements[plate].update(plate_body());
  const int settle_steps = static_cast<int>(std::ceil(s.settle_s / sim.world().dt_s));
  for (int k = 0; k < settle_steps; ++k) sim.step();
  // The plate moves down from touching the settled rock's top.
  double rock_top = -1e300;
  for (size_t i = 0; i < sim.world().bodies.size(); ++i)
    if (sim.world().bodies[i].dynamic()) rock_top = std::max(rock_top, sim.world().placements[i].bounds.hi.z());
  plate_body().x.z() = z_start + (rock_top - top);
  sim.world().placements[plate].update(plate_body());

  using K = ControlSegment::Kind;
  ControlProgram program;
  program.switch_after_step = true;
  program.frame_stiffness_N_m = s.frame_stiffness_N_m;
  program.segments.push_back({K::load_to, s.plate_speed_m_s, s.max_force_N, s.max_displacement_m, 0.0});
  if (s.hold_s > 0.0) program.segments.push_back({K::hold, s.plate_speed_m_s, s.max_force_N, 0.0, s.hold_s});
  program.segments.push_back({K::unload_to, s.plate_speed_m_s, 0.0, 0.0, 0.0});
  PlateController controller(program);
  LoadTestOptions o;
  o.record_every = s.record_every;
  o.sample_after_breaks = true;
  o.max_steps = static_cast<std::int64_t>(50.0 * (2.0 * s.max_displacement_m / s.plate_speed_m_s + s.hold_s) / sim.world().dt_s + 1e5);
  for (RunObserver* ob : observers) ob->stage(sim, "load");
  r.test = run_load_test(sim, plate_id, controller, &events, o, observers);
  r.fragments_final = sim.world().dynamic_count();
  for (const Body& b : sim.world().bodies)
    if (b.dynamic()) r.volume_final_m3 += b.shape->local.volume();
  return r;
}

}  // namespace ballast::sim
