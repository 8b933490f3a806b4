// Reading a scene file (TOML, docs/scene.md). Every key is checked: an unknown key, a value of the
// wrong type or out of range is a SimError naming the file, the line and the key.
#include <cmath>
#include <filesystem>
#include <set>
#include <sstream>
#include <toml++/toml.h>

#include "ballast/shape/io/shape_set.h"
#include "ballast/sim/scene.h"
#include "ballast/sim/sim_error.h"

namespace ballast::sim {
namespace {

namespace fs = std::filesystem;

// One TOML table with its keys checked off as they are read.
class Table {
 public:
  Table(const toml::table& t, std::string file, std::string where) : t_(t), file_(std::move(file)), where_(std::move(where)) {}

  [[noreturn]] void fail(const toml::node* node, const std::string& key, const std::string& what) const {
    const auto& src = node ? node->source() : t_.source();
    std::ostringstream m;
    m << file_ << ":" << src.begin.line << ": " << (where_.empty() ? "" : where_ + ".") << key << ": " << what;
    throw SimError(m.str());
  }

  const toml::node* node(const std::string& key) {
    seen_.insert(key);
    return t_.get(key);
  }

  double number(const std::string& key, double fallback, nlohmann::json& echo, const std::string& unit_note = "") {
    const toml::node* n = node(key);
    double v = fallback;
    if (n) {
      if (n->is_integer())
        v = static_cast<double>(n->as_integer()->get());
      else if (n->is_floating_point())
        v = n->as_floating_point()->get();
      else
        fail(n, key, "expected a number" + (unit_note.empty() ? "" : " (" + unit_note + ")"));
      if (!std::isfinite(v)) fail(n, key, "expected a finite number");
    }
    echo[key] = v;
    return v;
  }
  double positive(const std::string& key, double fallback, nlohmann::json& echo, const std::string& unit) {
    const double v = number(key, fallback, echo, unit);
    if (!(v > 0.0)) fail(node(key), key, "expected a positive value in " + unit + ", got " + std::to_string(v));
    return v;
  }
  std::int64_t integer(const std::string& key, std::int64_t fallback, nlohmann::json& echo, std::int64_t min_value) {
    const toml::node* n = node(key);
    std::int64_t v = fallback;
    if (n) {
      if (!n->is_integer()) fail(n, key, "expected an integer");
      v = n->as_integer()->get();
      if (v < min_value) fail(n, key, "expected an integer >= " + std::to_string(min_value) + ", got " + std::to_string(v));
    }
    echo[key] = v;
    return v;
  }
  bool boolean(const std::string& key, bool fallback, nlohmann::json& echo) {
    const toml::node* n = node(key);
    bool v = fallback;
    if (n) {
      if (!n->is_boolean()) fail(n, key, "expected true or false");
      v = n->as_boolean()->get();
    }
    echo[key] = v;
    return v;
  }
  std::string text(const std::string& key, const std::string& fallback, nlohmann::json& echo,
                   const std::set<std::string>& allowed = {}) {
    const toml::node* n = node(key);
    std::string v = fallback;
    if (n) {
      if (!n->is_string()) fail(n, key, "expected a string");
      v = n->as_string()->get();
    }
    if (!allowed.empty() && !allowed.count(v)) {
      std::string list;
      for (const auto& a : allowed) list += (list.empty() ? "" : " | ") + a;
      fail(n, key, "expected one of " + list + ", got '" + v + "'");
    }
    echo[key] = v;
    return v;
  }
  std::string required_text(const std::string& key, nlohmann::json& echo) {
    if (!t_.get(key)) fail(nullptr, key, "required");
    return text(key, "", echo);
  }
  Vec3 vec3(const std::string& key, const Vec3& fallback, nlohmann::json& echo, const std::string& unit) {
    const toml::node* n = node(key);
    Vec3 v = fallback;
    if (n) {
      const toml::array* a = n->as_array();
      if (!a || a->size() != 3) fail(n, key, "expected three numbers [x, y, z] in " + unit);
      for (int i = 0; i < 3; ++i) {
        const toml::node& e = *a->get(i);
        if (e.is_integer())
          v(i) = static_cast<double>(e.as_integer()->get());
        else if (e.is_floating_point())
          v(i) = e.as_floating_point()->get();
        else
          fail(n, key, "expected three numbers [x, y, z] in " + unit);
      }
      if (!v.allFinite()) fail(n, key, "expected finite numbers");
    }
    echo[key] = {v.x(), v.y(), v.z()};
    return v;
  }
  void finish() const {
    for (const auto& [k, v] : t_)
      if (!seen_.count(std::string(k.str()))) fail(&v, std::string(k.str()), "unknown key (see docs/scene.md)");
  }
  const toml::table& raw() const { return t_; }

 private:
  const toml::table& t_;
  std::string file_, where_;
  std::set<std::string> seen_;
};

std::vector<const toml::table*> tables_of(const toml::table& root, const std::string& key, const std::string& file) {
  std::vector<const toml::table*> out;
  const toml::node* n = root.get(key);
  if (!n) return out;
  const toml::array* a = n->as_array();
  if (!a) {
    std::ostringstream m;
    m << file << ":" << n->source().begin.line << ": " << key << ": expected an array of tables [[" << key << "]]";
    throw SimError(m.str());
  }
  for (const auto& e : *a) {
    if (!e.as_table()) {
      std::ostringstream m;
      m << file << ":" << e.source().begin.line << ": " << key << ": expected a table";
      throw SimError(m.str());
    }
    out.push_back(e.as_table());
  }
  return out;
}

const toml::table& subtable(const toml::table& root, const std::string& key, const std::string& file) {
  static const toml::table empty;
  const toml::node* n = root.get(key);
  if (!n) return empty;
  if (!n->as_table()) {
    std::ostringstream m;
    m << file << ":" << n->source().begin.line << ": " << key << ": expected a table [" << key << "]";
    throw SimError(m.str());
  }
  return *n->as_table();
}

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
  if (set.shapes.empty()) throw SimError(file + ": no bodies in the file");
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

Scene read_scene(const std::string& path) {
  toml::table root;
  try {
    root = toml::parse_file(path);
  } catch (const toml::parse_error& e) {
    std::ostringstream m;
    m << path << ":" << e.source().begin.line << ": " << e.description();
    throw SimError(m.str());
  }
  Scene sc;
  sc.path = path;
  const fs::path base = fs::path(path).parent_path();
  auto resolve = [&](const std::string& f) { return fs::path(f).is_absolute() ? f : (base / f).lexically_normal().string(); };
  nlohmann::json& echo = sc.echo;
  echo["units"] = "SI: m, kg, s, N, J; angles in degrees";

  {
    Table t(subtable(root, "engine", path), path, "engine");
    auto& e = echo["engine"];
    EngineSettings& s = sc.engine;
    s.gravity_m_s2 = t.vec3("gravity", s.gravity_m_s2, e, "m/s^2");
    s.damping = t.number("damping", s.damping, e);
    if (!(s.damping >= 0.0 && s.damping < 1.0)) t.fail(t.node("damping"), "damping", "expected a Cundall damping factor from 0 to below 1");
    s.dt_s = t.number("dt", 0.0, e, "s");
    if (s.dt_s < 0.0) t.fail(t.node("dt"), "dt", "expected a positive time step in s (or omit it)");
    s.dt_safety = t.number("dt_safety", s.dt_safety, e);
    if (!(s.dt_safety > 0.0 && s.dt_safety <= 1.0)) t.fail(t.node("dt_safety"), "dt_safety", "expected a fraction in (0, 1]");
    s.dt_check_every = static_cast<int>(t.integer("dt_check_every", s.dt_check_every, e, 1));
    const std::string pol = t.text("on_unstable", "adapt", e, {"adapt", "warn", "stop"});
    s.on_unstable = pol == "warn" ? UnstablePolicy::warn : pol == "stop" ? UnstablePolicy::stop : UnstablePolicy::adapt;
    s.dt_grow_margin = t.number("dt_grow_margin", s.dt_grow_margin, e);
    if (!(s.dt_grow_margin >= 1.0)) t.fail(t.node("dt_grow_margin"), "dt_grow_margin", "expected a factor of at least 1");
    s.verlet_margin_rel = t.number("verlet_margin", s.verlet_margin_rel, e);
    if (!(s.verlet_margin_rel > 0.0 && s.verlet_margin_rel <= 2.0))
      t.fail(t.node("verlet_margin"), "verlet_margin", "expected a fraction of the smallest r_eq in (0, 2]");
    s.blowup_factor = t.positive("blowup_factor", s.blowup_factor, e, "multiples of the energy put in");
    s.threads = static_cast<int>(t.integer("threads", 0, e, 0));
    t.finish();
  }
  {
    Table t(subtable(root, "run", path), path, "run");
    auto& e = echo["run"];
    sc.end.steps = t.integer("steps", 0, e, 0);
    sc.end.end_time_s = t.number("end_time", 0.0, e, "s");
    if (sc.end.end_time_s < 0.0) t.fail(t.node("end_time"), "end_time", "expected a non-negative time in s");
    sc.end.kinetic_below_J = t.number("kinetic_below", -1.0, e, "J");
    sc.end.min_steps = t.integer("min_steps", 0, e, 0);
    sc.max_initial_overlap = t.number("max_initial_overlap", sc.max_initial_overlap, e);
    if (!(sc.max_initial_overlap >= 0.0 && sc.max_initial_overlap < 1.0))
      t.fail(t.node("max_initial_overlap"), "max_initial_overlap", "expected a fraction of the smaller body's volume in [0, 1)");
    if (sc.end.steps == 0 && sc.end.end_time_s == 0.0 && sc.end.kinetic_below_J < 0.0)
      t.fail(nullptr, "steps", "give an end condition: steps, end_time or kinetic_below");
    t.finish();
  }
  {
    Table t(subtable(root, "output", path), path, "output");
    auto& e = echo["output"];
    sc.output.probe_every = static_cast<int>(t.integer("probe_every", sc.output.probe_every, e, 1));
    sc.output.vtk_every = static_cast<int>(t.integer("vtk_every", sc.output.vtk_every, e, 0));
    sc.output.checkpoint_every = static_cast<int>(t.integer("checkpoint_every", sc.output.checkpoint_every, e, 0));
    sc.output.vtk = t.boolean("vtk", sc.output.vtk, e);
    t.finish();
  }

  World& w = sc.world;
  const auto mats = tables_of(root, "material", path);
  if (mats.empty()) throw SimError(path + ": no [[material]]: at least one material is required");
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
    t.finish();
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
    t.finish();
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
        const Vec3 p = t.vec3("point", Vec3::Zero(), e, "m"), n = t.vec3("normal", Vec3::UnitZ(), e, "unit vector");
        if (!(n.norm() > 0.0)) t.fail(t.node("normal"), "normal", "expected a non-zero vector");
        facets = square_facets(p, n, t.positive("size", 1.0, e, "m"));
      } else {
        const std::string file = resolve(t.required_text("file", e));
        for (const auto& s : io::read_shapes_any(file).shapes)
          for (int f = 0; f < s.shape.num_faces(); ++f) {
            const auto loop = s.shape.face(f);
            for (size_t k = 1; k + 1 < loop.size(); ++k)
              facets.push_back({{s.shape.vertices()[loop[0]], s.shape.vertices()[loop[k]], s.shape.vertices()[loop[k + 1]]}});
          }
      }
    } catch (const SimError& err) {
      t.fail(nullptr, type, err.what());
    } catch (const std::exception& err) {
      t.fail(nullptr, type, err.what());
    }
    t.finish();
    add_wall_facets(w, facets, mat, thick);
    e["facets"] = facets.size();
    echo["walls"].push_back(e);
  }
  for (const toml::table* bt : tables_of(root, "bodies", path)) {
    Table t(*bt, path, "bodies");
    nlohmann::json e;
    const std::string file = resolve(t.required_text("file", e));
    const int mat = material_of(t, e);
    const BodyKind kind = kind_of(t.text("kind", "dynamic", e, {"dynamic", "driven", "fixed"}));
    const Vec3 tr = t.vec3("translate", Vec3::Zero(), e, "m");
    const Vec3 v = t.vec3("velocity", Vec3::Zero(), e, "m/s");
    const Vec3 om = t.vec3("angular_velocity", Vec3::Zero(), e, "rad/s");
    // Optional lattice: the k-th shape's centroid goes to origin + spacing (i, j, l), filling rows of
    // `columns` = [nx, ny] first (shape files hold rocks at arbitrary places, e.g. all at the origin).
    const bool lattice = t.raw().get("lattice_spacing") != nullptr;
    double spacing = 0.0;
    Vec3 origin = Vec3::Zero();
    std::int64_t nx = 1, ny = 1;
    if (lattice) {
      spacing = t.positive("lattice_spacing", 0.0, e, "m");
      origin = t.vec3("lattice_origin", Vec3::Zero(), e, "m");
      const toml::node* n = t.node("lattice_columns");
      const toml::array* a = n ? n->as_array() : nullptr;
      if (!a || a->size() != 2 || !a->get(0)->is_integer() || !a->get(1)->is_integer() ||
          a->get(0)->as_integer()->get() < 1 || a->get(1)->as_integer()->get() < 1)
        t.fail(n, "lattice_columns", "expected two positive integers [nx, ny]");
      nx = a->get(0)->as_integer()->get();
      ny = a->get(1)->as_integer()->get();
      e["lattice_columns"] = {nx, ny};
    }
    t.finish();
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
  if (w.dynamic_count() == 0) throw SimError(path + ": no dynamic bodies: add a [[bodies]] entry");
  for (const auto& [k, v] : root) {
    static const std::set<std::string> known{"engine", "run", "output", "material", "pair", "walls", "bodies"};
    if (!known.count(std::string(k.str()))) {
      std::ostringstream m;
      m << path << ":" << v.source().begin.line << ": " << k.str() << ": unknown section (see docs/scene.md)";
      throw SimError(m.str());
    }
  }
  return sc;
}

}  // namespace ballast::sim
