// Reading a scene file (TOML, docs/scene.md). Every key is checked: an unknown key, a value of the
// wrong type or out of range is a SimError naming the file, the line and the key.
#include <cmath>
#include <filesystem>
#include <set>
#include <sstream>
#include <toml++/toml.h>

#include "ballast/shape/io/shape_set.h"
#include "ballast/shape/types.h"
#include "ballast/sim/config/checked_table.h"
#include "ballast/sim/config/schema.h"
#include "ballast/sim/scene.h"
#include "ballast/sim/sim_error.h"

namespace ballast::sim {
namespace {

namespace fs = std::filesystem;
using config::CheckedTable;
using config::subtable;
using config::tables_of;
using Table = CheckedTable;

// Caps on the scene's vectors. Faster, stronger or farther than any ballast test by orders of magnitude,
// and small enough that kinetic and potential energies stay finite: 1e300 m/s is refused here instead
// of filling probes.csv with inf.
constexpr double kMaxGravity_m_s2 = 1e4;      // 1000 g
constexpr double kMaxSpeed_m_s = 1e4;
constexpr double kMaxAngularSpeed_rad_s = 1e6;
constexpr double kMaxPosition_m = 1e6;

BodyKind kind_of(const std::string& s) {
  return s == "driven" ? BodyKind::driven : s == "fixed" ? BodyKind::fixed : BodyKind::dynamic;
}

}  // namespace

void add_wall_facets(World& world, const std::vector<Facet>& facets, int material, double thickness_m) {
  const auto solids = facet_solids(facets, thickness_m);
  for (size_t i = 0; i < solids.size(); ++i) {
    Body b = make_body(solids[i], material, BodyKind::fixed, 0.0);
    b.facet = true;
    b.facet_normal_local = b.q.conjugate() * facets[i].normal();
    world.add(std::move(b));
  }
}

int add_bodies_from_file(World& world, const std::string& file, int material, BodyKind kind, const Vec3& translate,
                         const Vec3& velocity, const Vec3& angular_velocity) {
  const auto set = io::read_shapes_any(file);
  if (set.shapes.empty()) throw InputError(file + ": no bodies in the file");
  const double density = kind == BodyKind::dynamic ? world.materials[material].density_kg_m3 : 0.0;
  for (const auto& e : set.shapes) {
    Body b = make_body(translate.isZero() ? e.shape : e.shape.translated(translate), material, kind, density);
    b.v = velocity;
    b.w = angular_velocity;
    if (kind == BodyKind::dynamic) b.L = b.rotation() * b.inertia_kg_m2.cwiseProduct(b.rotation().transpose() * b.w);
    world.add(std::move(b));
  }
  return static_cast<int>(set.shapes.size());
}

config::Schema engine_schema(EngineSettings& s, std::optional<double>& dt, std::string& on_unstable) {
  using config::Range;
  config::Schema c("engine");
  c.vec3("gravity", &s.gravity_m_s2, "m/s^2", "gravity", kMaxGravity_m_s2)
      .number("damping", &s.damping, "1", "Cundall non-viscous damping: each force and torque component scaled by (1 - damping sign(F v))",
              Range::fraction())
      .optional_number("dt", &dt, "s", "time step; refused above the a-priori critical step (unset: dt_safety x that step)",
                       Range::positive())
      .number("dt_safety", &s.dt_safety, "1", "fraction of a critical step used when the step is chosen or adapted", {0.0, 1.0, true, false})
      .integer("dt_check_every", &s.dt_check_every, "steps between checks of the critical step on the current contacts", 1, 1000000)
      .choice("on_unstable", &on_unstable, {"adapt", "warn", "stop"},
              "when dt exceeds the current critical step: adapt (reduce dt, note it), warn (note it), stop (checkpoint, exit 1)")
      .number("dt_grow_margin", &s.dt_grow_margin, "1", "an adapted step grows back once dt_safety x the critical step exceeds it by this factor",
              {1.0, 1e3})
      .number("verlet_margin", &s.verlet_margin_rel, "1", "Verlet margin of the broad phase, a fraction of the smallest r_eq", {0.0, 2.0, true, false})
      .number("blowup_factor", &s.blowup_factor, "1", "stop when the kinetic energy exceeds this multiple of the energy put in", Range::positive())
      .number("max_energy_residual", &s.max_energy_residual, "1",
              "stop when the energy balance residual exceeds this fraction of the ledger's largest term (0: unchecked)",
              Range::non_negative())
      .integer("threads", &s.threads, "OpenMP threads, 0 = all cores; results are identical for any count", 0, 1024);
  return c;
}

config::Schema run_schema(EndCondition& e, double& max_overlap) {
  using config::Range;
  config::Schema c("run");
  c.count("steps", &e.steps, "stop after this many steps in total (a restart continues the count; 0: unused)", 0, 1ll << 53)
      .number("end_time", &e.end_time_s, "s", "stop at this simulated time (0: unused)", Range::non_negative())
      .number("kinetic_below", &e.kinetic_below_J, "J", "stop once the kinetic energy is below this (negative: unused)")
      .count("min_steps", &e.min_steps, "kinetic_below applies only after this many steps", 0, 1ll << 53)
      .number("max_initial_overlap", &max_overlap, "1", "refuse a scene whose bodies overlap by more than this fraction of the smaller volume",
              Range::fraction());
  return c;
}

config::Schema output_schema(OutputSettings& o) {
  config::Schema c("output");
  c.integer("probe_every", &o.probe_every, "steps between rows of probes.csv", 1, 1000000000)
      .integer("vtk_every", &o.vtk_every, "steps between VTK frames (0: the first and last only)", 0, 1000000000)
      .integer("checkpoint_every", &o.checkpoint_every, "steps between checkpoints (0: at the end and before an abnormal stop)", 0,
               1000000000)
      .boolean("vtk", &o.vtk, "write the VTK series at all");
  return c;
}

config::Schema scene_mechanisms_schema(MechanismSettings& m) {
  config::Schema c("mechanisms");
  c.mechanisms(&m, true);
  return c;
}

Scene read_scene(const std::string& path) {
  const toml::table root = config::parse_toml_file(path);
  config::only_sections(root, {"engine", "run", "output", "mechanisms", "material", "pair", "walls", "bodies"}, path,
                        "docs/scene.md");
  Scene sc;
  sc.path = path;
  const fs::path base = fs::path(path).parent_path();
  auto resolve = [&](const std::string& f) { return fs::path(f).is_absolute() ? f : (base / f).lexically_normal().string(); };
  nlohmann::json& echo = sc.echo;
  echo["units"] = "SI: m, kg, s, N, J; angles in degrees";

  {
    CheckedTable t(subtable(root, "engine", path), path, "engine");
    std::optional<double> dt;
    std::string policy = "adapt";
    const config::Schema schema = engine_schema(sc.engine, dt, policy);
    schema.read(t);
    t.finish("docs/scene.md");
    sc.engine.dt_s = dt.value_or(0.0);
    sc.engine.on_unstable = policy == "warn" ? UnstablePolicy::warn : policy == "stop" ? UnstablePolicy::stop : UnstablePolicy::adapt;
    echo["engine"] = schema.echo();
  }
  {
    CheckedTable t(subtable(root, "run", path), path, "run");
    const config::Schema schema = run_schema(sc.end, sc.max_initial_overlap);
    schema.read(t);
    echo["run"] = schema.echo();
    if (sc.end.steps == 0 && sc.end.end_time_s == 0.0 && sc.end.kinetic_below_J < 0.0)
      t.fail(nullptr, "steps", "give an end condition: steps, end_time or kinetic_below");
    t.finish("docs/scene.md");
  }
  {
    CheckedTable t(subtable(root, "output", path), path, "output");
    const config::Schema schema = output_schema(sc.output);
    schema.read(t);
    t.finish("docs/scene.md");
    echo["output"] = schema.echo();
  }
  {
    CheckedTable t(subtable(root, "mechanisms", path), path, "mechanisms");
    const config::Schema schema = scene_mechanisms_schema(sc.mechanisms);
    schema.read(t);
    t.finish("docs/config.md");
    echo["mechanisms"] = to_json(sc.mechanisms);
  }

  World& w = sc.world;
  const auto mats = tables_of(root, "material", path);
  if (mats.empty()) throw InputError(path + ": no [[material]]: at least one material is required");
  for (const toml::table* mt : mats) {
    Table t(*mt, path, "material");
    nlohmann::json e;
    Material m;
    m.name = t.required_text("name", e);
    m.density_kg_m3 = t.number("density", m.density_kg_m3, e, "kg/m^3");
    m.kv_N_m3 = t.number("kv", m.kv_N_m3, e, "N/m^3");
    m.ks_N_m = t.number("ks", m.ks_N_m, e, "N/m");
    m.friction_deg = t.number("friction_deg", m.friction_deg, e, "degrees");
    m.crushable = t.boolean("crushable", m.crushable, e);
    t.finish("docs/scene.md");
    try {
      w.materials.add(m, "material '" + m.name + "'");
    } catch (const SimError& err) {
      t.fail(nullptr, m.name, err.what());
    }
    echo["materials"].push_back(e);
  }
  auto material_of = [&](Table& t, nlohmann::json& e) {
    const std::string name = t.required_text("material", e);
    const int id = w.materials.find(name);
    if (id < 0) t.fail(t.node("material"), "material", "no material named '" + name + "'");
    return id;
  };
  for (const toml::table* pt : tables_of(root, "pair", path)) {
    Table t(*pt, path, "pair");
    nlohmann::json e;
    const toml::node* n = t.node("materials");
    const toml::array* a = n ? n->as_array() : nullptr;
    if (!a || a->size() != 2 || !a->get(0)->is_string() || !a->get(1)->is_string())
      t.fail(n, "materials", "expected two material names [\"a\", \"b\"]");
    const std::string na = a->get(0)->as_string()->get(), nb = a->get(1)->as_string()->get();
    const int ia = w.materials.find(na), ib = w.materials.find(nb);
    if (ia < 0 || ib < 0) t.fail(n, "materials", "no material named '" + (ia < 0 ? na : nb) + "'");
    e["materials"] = {na, nb};
    const double kv = t.number("kv", 0.0, e, "N/m^3"), ks = t.number("ks", 0.0, e, "N/m"),
                 phi = t.number("friction_deg", 0.0, e, "degrees");
    t.finish("docs/scene.md");
    try {
      w.materials.set_pair(ia, ib, kv, ks, phi, "pair");
    } catch (const SimError& err) {
      t.fail(nullptr, "pair", err.what());
    }
    echo["pairs"].push_back(e);
  }
  for (const toml::table* wt : tables_of(root, "walls", path)) {
    Table t(*wt, path, "walls");
    nlohmann::json e;
    const std::string type = t.text("type", "", e, {"prism_tube", "plane", "facets"});
    const int mat = material_of(t, e);
    const double thick = t.positive("thickness", 0.05, e, "m");
    std::vector<Facet> facets;
    try {
      if (type == "prism_tube") {
        const double r = t.positive("corner_radius", 0.075, e, "m"), h = t.positive("height", 0.3, e, "m");
        const int segs = static_cast<int>(t.integer("segments", 10, e, 3));
        const double z0 = t.number("z0", 0.0, e, "m");
        facets = prism_tube_facets(r, h, segs, z0);
        if (t.boolean("bottom", true, e)) {
          const auto cap = prism_cap_facets(r, segs, z0, true);
          facets.insert(facets.end(), cap.begin(), cap.end());
        }
      } else if (type == "plane") {
        const Vec3 p = t.vec3("point", Vec3::Zero(), e, "m", kMaxPosition_m), n = t.vec3("normal", Vec3::UnitZ(), e, "unit vector");
        if (!(n.norm() > 0.0)) t.fail(t.node("normal"), "normal", "expected a non-zero vector");
        const double size = t.positive("size", 1.0, e, "m");
        if (size > kMaxPosition_m) t.fail(t.node("size"), "size", "expected at most 1e+06 m");
        facets = square_facets(p, n, size);
      } else {
        const std::string file = resolve(t.required_text("file", e));
        for (const auto& s : io::read_shapes_any(file).shapes)
          for (int f = 0; f < s.shape.num_faces(); ++f) {
            const auto loop = s.shape.face(f);
            for (size_t k = 1; k + 1 < loop.size(); ++k)
              facets.push_back({{s.shape.vertices()[loop[0]], s.shape.vertices()[loop[k]], s.shape.vertices()[loop[k + 1]]}});
          }
      }
    } catch (const InputError&) {
      throw;  // a key of this wall: names its own line already
    } catch (const SimError& err) {
      t.fail(nullptr, type, err.what());
    } catch (const std::exception& err) {
      t.fail(nullptr, type, err.what());
    }
    t.finish("docs/scene.md");
    try {
      add_wall_facets(w, facets, mat, thick);
    } catch (const GeometryError& err) {  // facets too large or too thin to make solids of (found by fuzz_scene)
      t.fail(nullptr, type, std::string("its facets cannot be made into wall solids: ") + err.what());
    }
    e["facets"] = facets.size();
    echo["walls"].push_back(e);
  }
  for (const toml::table* bt : tables_of(root, "bodies", path)) {
    Table t(*bt, path, "bodies");
    nlohmann::json e;
    const std::string file = resolve(t.required_text("file", e));
    const int mat = material_of(t, e);
    const BodyKind kind = kind_of(t.text("kind", "dynamic", e, {"dynamic", "driven", "fixed"}));
    const Vec3 tr = t.vec3("translate", Vec3::Zero(), e, "m", kMaxPosition_m);
    const Vec3 v = t.vec3("velocity", Vec3::Zero(), e, "m/s", kMaxSpeed_m_s);
    const Vec3 om = t.vec3("angular_velocity", Vec3::Zero(), e, "rad/s", kMaxAngularSpeed_rad_s);
    // Optional lattice: the k-th shape's centroid goes to origin + spacing (i, j, l), filling rows of
    // `columns` = [nx, ny] first (shape files hold rocks at arbitrary places, e.g. all at the origin).
    const bool lattice = t.raw().get("lattice_spacing") != nullptr;
    double spacing = 0.0;
    Vec3 origin = Vec3::Zero();
    std::int64_t nx = 1, ny = 1;
    if (lattice) {
      spacing = t.positive("lattice_spacing", 0.0, e, "m");
      origin = t.vec3("lattice_origin", Vec3::Zero(), e, "m", kMaxPosition_m);
      const toml::node* n = t.node("lattice_columns");
      const toml::array* a = n ? n->as_array() : nullptr;
      if (!a || a->size() != 2 || !a->get(0)->is_integer() || !a->get(1)->is_integer() ||
          a->get(0)->as_integer()->get() < 1 || a->get(1)->as_integer()->get() < 1)
        t.fail(n, "lattice_columns", "expected two positive integers [nx, ny]");
      nx = a->get(0)->as_integer()->get();
      ny = a->get(1)->as_integer()->get();
      e["lattice_columns"] = {nx, ny};
    }
    t.finish("docs/scene.md");
    try {
      const size_t first = w.bodies.size();
      e["count"] = add_bodies_from_file(w, file, mat, kind, tr, v, om);
      if (lattice)
        for (size_t k = first; k < w.bodies.size(); ++k) {
          const auto i = static_cast<std::int64_t>(k - first);
          w.bodies[k].x = origin + tr + spacing * Vec3(double(i % nx), double((i / nx) % ny), double(i / (nx * ny)));
          w.placements[k].update(w.bodies[k]);
        }
    } catch (const std::exception& err) {
      t.fail(nullptr, "file", err.what());
    }
    echo["bodies"].push_back(e);
  }
  if (w.dynamic_count() == 0) throw InputError(path + ": no dynamic bodies: add a [[bodies]] entry");
  w.contact_model = make_contact_model(sc.mechanisms);
  return sc;
}

}  // namespace ballast::sim
