// The Hummel test scenario: device, filling by deposition, loading with crushing, outputs.
#include "ballast/sim/scenarios/hummel.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <map>
#include <sstream>

#include "ballast/shape/io/atomic_file.h"
#include "ballast/shape/io/vtk.h"
#include "ballast/shape/io/yade_text.h"
#include "ballast/shape/random_shapes.h"
#include "ballast/shape/report/html.h"
#include "ballast/shape/report/plot.h"
#include "ballast/shape/shape_stats/sieve_size.h"
#include "ballast/sim/scene.h"
#include "ballast/sim/sim_error.h"
#include "ballast/sim/vtk_frames.h"

namespace ballast::sim {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

struct Device {
  int rock = 0, steel = 0;
};

Device add_device(World& w, const HummelSettings& s) {
  Device d;
  d.rock = w.materials.add(s.rock, "rock");
  d.steel = w.materials.add(s.steel, "steel");
  auto facets = prism_tube_facets(s.tube_corner_radius_m, s.tube_height_m, s.tube_segments, 0.0);
  const auto cap = prism_cap_facets(s.tube_corner_radius_m, s.tube_segments, 0.0, true);
  facets.insert(facets.end(), cap.begin(), cap.end());
  add_wall_facets(w, facets, d.steel, 0.05);
  return d;
}

double inner_radius(const HummelSettings& s) { return s.tube_corner_radius_m * std::cos(M_PI / s.tube_segments); }

EngineSettings engine(const HummelSettings& s, double damping) {
  EngineSettings e;
  e.damping = damping;
  e.dt_safety = s.dt_safety;
  return e;
}

double max_centroid_z(const World& w) {
  double z = -1e300;
  for (const Body& b : w.bodies)
    if (b.dynamic()) z = std::max(z, b.x.z());
  return z;
}

double pack_top(const World& w) {
  double z = -1e300;
  for (size_t i = 0; i < w.bodies.size(); ++i)
    if (w.bodies[i].dynamic()) z = std::max(z, w.placements[i].bounds.hi.z());
  return z;
}

// Steps until the kinetic energy is below the threshold (after a minimum time) or the time is up.
std::int64_t settle(Simulation& sim, const HummelSettings& s, double min_s) {
  const double t_end = sim.world().time_s + s.settle_max_s, t_min = sim.world().time_s + min_s;
  std::int64_t steps = 0;
  while (sim.world().time_s < t_end) {
    sim.step();
    ++steps;
    if (sim.world().time_s > t_min && sim.world().energy.kinetic_J < s.settle_kinetic_J) break;
  }
  return steps;
}

// EN 933-2 sieve series (mm) with the 22/32 grading sieves added.
const std::vector<double> kSieves_mm{0.063, 0.125, 0.25, 0.5, 1, 2, 4, 5.6, 8, 11.2, 16, 22, 22.4, 31.5, 32, 40, 45, 63};

struct Sample {
  std::vector<double> sieve_m, mass_kg;
  double total_kg = 0.0;
};

Sample sample_of(const World& w) {
  Sample s;
  for (const Body& b : w.bodies)
    if (b.dynamic()) {
      s.sieve_m.push_back(sieve_size_m(b.shape->local));
      s.mass_kg.push_back(b.mass_kg);
      s.total_kg += b.mass_kg;
    }
  return s;
}

std::vector<double> passing_percent(const Sample& s) {
  std::vector<double> out;
  for (double ap : kSieves_mm) {
    double m = 0.0;
    for (size_t i = 0; i < s.sieve_m.size(); ++i)
      if (s.sieve_m[i] < 1e-3 * ap) m += s.mass_kg[i];
    out.push_back(s.total_kg > 0 ? 100.0 * m / s.total_kg : 0.0);
  }
  return out;
}

// A side view of the sample (x right, z up), faces painted far to near, shaded by their normal.
std::string sample_svg(const World& w, int width_px, const std::string& title) {
  struct Poly {
    double depth;
    std::vector<std::pair<double, double>> p;
    double shade;
    bool plate;
  };
  std::vector<Poly> polys;
  double xmin = 1e300, xmax = -1e300, zmin = 1e300, zmax = -1e300;
  const Vec3 light = Vec3(-0.4, 0.8, 0.45).normalized();
  for (size_t i = 0; i < w.bodies.size(); ++i) {
    const Body& b = w.bodies[i];
    if (b.facet) continue;
    const Placement& pl = w.placements[i];
    const auto& shape = b.shape->local;
    for (int f = 0; f < shape.num_faces(); ++f) {
      const Vec3 n = pl.planes[f].n;
      if (n.y() >= 0.0) continue;  // the viewer looks along +y
      Poly poly;
      poly.depth = 0.0;
      for (int v : shape.face(f)) {
        const Vec3& x = pl.vertices[v];
        poly.p.push_back({x.x(), x.z()});
        poly.depth += x.y();
        xmin = std::min(xmin, x.x());
        xmax = std::max(xmax, x.x());
        zmin = std::min(zmin, x.z());
        zmax = std::max(zmax, x.z());
      }
      poly.depth /= static_cast<double>(shape.face(f).size());
      poly.shade = 0.35 + 0.65 * std::abs(n.dot(light));
      poly.plate = b.kind == BodyKind::driven;
      polys.push_back(std::move(poly));
    }
  }
  std::sort(polys.begin(), polys.end(), [](const Poly& a, const Poly& b) { return a.depth > b.depth; });
  if (polys.empty()) return "<p>(no bodies)</p>";
  const double sx = xmax - xmin, sz = zmax - zmin, scale = width_px / sx;
  const int height_px = static_cast<int>(std::ceil(sz * scale));
  std::ostringstream o;
  o << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << width_px << "\" height=\"" << height_px
    << "\" viewBox=\"0 0 " << width_px << ' ' << height_px << "\" role=\"img\" aria-label=\"" << report::html_escape(title)
    << "\">";
  for (const Poly& p : polys) {
    const int g = static_cast<int>(std::clamp(p.shade, 0.0, 1.0) * 200.0);
    o << "<polygon fill=\"rgb(" << (p.plate ? g / 2 : g) << ',' << (p.plate ? g / 2 : g * 95 / 100) << ','
      << (p.plate ? g : g * 85 / 100) << ")\" stroke=\"#333\" stroke-width=\"0.3\" points=\"";
    for (auto [x, z] : p.p) o << (x - xmin) * scale << ',' << (zmax - z) * scale << ' ';
    o << "\"/>";
  }
  o << "</svg>";
  return o.str();
}

ConvexPolyhedron plate_polyhedron(const HummelSettings& s, double z_bottom) {
  const double r_corner = (inner_radius(s) - s.plate_clearance_m) / std::cos(M_PI / s.tube_segments);
  std::vector<Vec3> pts;
  for (int k = 0; k < s.tube_segments; ++k) {
    const double t = 2.0 * M_PI * k / s.tube_segments;
    for (double z : {z_bottom, z_bottom + s.plate_thickness_m}) pts.emplace_back(r_corner * std::cos(t), r_corner * std::sin(t), z);
  }
  return ConvexPolyhedron::from_points(pts);
}

std::string kn_label(double f) {
  std::ostringstream o;
  o << f / 1000.0;
  return o.str();
}

}  // namespace

void validate(const HummelSettings& s) {
  auto pos = [](double v, const char* what) {
    if (!(v > 0.0 && std::isfinite(v))) throw SimError(std::string(what) + ": expected a positive value");
  };
  pos(s.tube_corner_radius_m, "tube_corner_radius");
  pos(s.tube_height_m, "tube_height");
  pos(s.sample_height_m, "sample_height");
  pos(s.plate_thickness_m, "plate_thickness");
  pos(s.fill_spacing_factor, "fill_spacing_factor");
  pos(s.fill_height_m, "fill_height");
  pos(s.settle_kinetic_J, "settle_kinetic");
  pos(s.settle_max_s, "settle_max");
  pos(s.plate_speed_m_s, "plate_speed");
  if (s.tube_segments < 3) throw SimError("tube_segments: expected at least 3");
  if (!(s.plate_clearance_m >= 0.0 && s.plate_clearance_m < 0.5 * inner_radius(s)))
    throw SimError("plate_clearance: expected a gap from 0 to half the tube's inner radius, m");
  if (s.sample_height_m >= s.tube_height_m) throw SimError("sample_height: must be below the tube height");
  if (s.fill_spacing_factor < 1.0) throw SimError("fill_spacing_factor: below 1 the filled rocks would overlap");
  if (s.max_fill_rounds < 1) throw SimError("max_fill_rounds: expected at least 1");
  if (s.peak_forces_N.empty()) throw SimError("peak forces: give at least one");
  for (double f : s.peak_forces_N)
    if (!(f > 0.0)) throw SimError("peak force: expected a positive force in N");
  pos(s.deposit_kv_N_m3, "deposit_kv");
  if (!(s.deposit_friction_deg >= 0.0 && s.deposit_friction_deg < 90.0))
    throw SimError("deposit_friction: expected an angle from 0 to below 90 degrees");
  if (!(s.deposit_damping >= 0.0 && s.deposit_damping < 1.0 && s.load_damping >= 0.0 && s.load_damping < 1.0))
    throw SimError("damping: expected factors from 0 to below 1");
  validate(s.crush);
}

nlohmann::json to_json(const HummelSettings& s) {
  auto mat = [](const Material& m) {
    return nlohmann::json{{"density_kg_m3", m.density_kg_m3}, {"kv_N_m3", m.kv_N_m3}, {"ks_N_m", m.ks_N_m},
                          {"friction_deg", m.friction_deg}, {"crushable", m.crushable}};
  };
  return {{"units", "SI"},
          {"device",
           {{"tube_corner_radius_m", s.tube_corner_radius_m},
            {"tube_inner_radius_m", inner_radius(s)},
            {"tube_segments", s.tube_segments},
            {"tube_height_m", s.tube_height_m},
            {"sample_height_m", s.sample_height_m},
            {"plate_clearance_m", s.plate_clearance_m},
            {"plate_thickness_m", s.plate_thickness_m},
            {"note", "not given by the seed: decagonal tube of facets, corners on a 150 mm circle (as Yade's facetCylinder)"}}},
          {"filling",
           {{"fill_spacing_factor", s.fill_spacing_factor},
            {"fill_height_m", s.fill_height_m},
            {"max_fill_rounds", s.max_fill_rounds},
            {"settle_kinetic_J", s.settle_kinetic_J},
            {"settle_max_s", s.settle_max_s},
            {"deposit_damping", s.deposit_damping},
            {"deposit_friction_deg", s.deposit_friction_deg},
            {"deposit_kv_N_m3", s.deposit_kv_N_m3},
            {"deposit_note", "while filling, every contact has deposit_friction_deg and at most deposit_kv_N_m3; the trimmed pack settles again with the real materials"},
            {"seed", s.seed}}},
          {"loading",
           {{"plate_speed_m_s", s.plate_speed_m_s},
            {"load_damping", s.load_damping},
            {"peak_forces_N", s.peak_forces_N},
            {"crushing", s.crushing},
            {"criterion", to_string(s.crush.criterion)},
            {"f0_Pa_m", s.crush.f0_Pa_m},
            {"min_fragment_r_eq_m", s.crush.min_r_eq_m}}},
          {"materials", {{"rock", mat(s.rock)}, {"steel", mat(s.steel)}, {"pair_rule", "series (Yade)"}}},
          {"dt_safety", s.dt_safety},
          {"time_step",
           {{"policy", "adapt: when the step exceeds the smallest critical step of the bodies on their current contacts "
                       "(checked every dt_check_every steps and after every break) it drops to dt_safety x that step; it grows "
                       "back when dt_safety x the critical step exceeds it by dt_grow_margin, never above dt_safety x the "
                       "a-priori step"},
            {"dt_check_every", engine(s, s.load_damping).dt_check_every},
            {"dt_grow_margin", engine(s, s.load_damping).dt_grow_margin}}},
          {"sieve_size", "intermediate side of the minimal-width box (as the generator)"},
          {"sieve_series_mm", kSieves_mm}};
}

io::ShapeSet fill_hummel(const std::vector<ConvexPolyhedron>& rocks, const HummelSettings& s, const std::string& dir,
                         nlohmann::json* summary) {
  validate(s);
  if (rocks.empty()) throw SimError("filling: the shape set is empty");
  const auto t0 = Clock::now();
  double d_max = 0.0;
  std::vector<ConvexPolyhedron> centred;
  for (const auto& r : rocks) {
    centred.push_back(r.translated(-r.centroid()));
    double rr = 0.0;
    for (const Vec3& v : centred.back().vertices()) rr = std::max(rr, v.norm());
    d_max = std::max(d_max, 2.0 * rr);
  }
  const double r_free = inner_radius(s) - 0.002;
  if (d_max > 2.0 * r_free) {
    std::ostringstream m;
    m.precision(3);
    m << "filling: rocks up to " << 1e3 * d_max << " mm across do not fit the tube (inner diameter "
      << 2e3 * inner_radius(s) << " mm)";
    throw SimError(m.str());
  }
  // Random sequential placement without overlap inside the tube (the seed's cuboid, widened to the
  // tube's inscribed circle), in rounds of fill_height; each rock randomly rotated.
  const double gap = (s.fill_spacing_factor - 1.0) * 0.5 * d_max;
  World w;
  HummelSettings deposit = s;
  deposit.rock.friction_deg = deposit.steel.friction_deg = s.deposit_friction_deg;
  deposit.rock.kv_N_m3 = std::min(s.rock.kv_N_m3, s.deposit_kv_N_m3);
  deposit.steel.kv_N_m3 = std::min(s.steel.kv_N_m3, s.deposit_kv_N_m3);
  const Device dev = add_device(w, deposit);
  Simulation sim(std::move(w), engine(s, s.deposit_damping));
  Rng rng(s.seed);
  size_t next = 0;
  int rounds = 0, placed = 0;
  std::int64_t steps = 0;
  while (rounds < s.max_fill_rounds) {
    const World& cw = sim.world();
    const bool any = cw.dynamic_count() > 0;
    if (any && max_centroid_z(cw) > s.sample_height_m + 0.5 * d_max) break;
    const double z0 = (any ? pack_top(cw) : 0.0) + 0.5 * d_max + 0.002;
    if (z0 + s.fill_height_m > s.tube_height_m)
      throw SimError("filling: the tube (tube_height) is too short for another fill round above the pack");
    std::vector<ConvexPolyhedron> round;
    int misses = 0;
    while (misses < 400) {
      const auto& shape = centred[next % centred.size()];
      const Mat3 R = random_rotation(rng).toRotationMatrix();
      const double rr = r_free * std::sqrt(uniform01(rng)), t = 2.0 * M_PI * uniform01(rng);
      const Vec3 at(rr * std::cos(t), rr * std::sin(t), z0 + s.fill_height_m * uniform01(rng));
      ConvexPolyhedron p = shape.transformed(R, at);
      bool ok = true;
      for (const Vec3& v : p.vertices())
        if (std::hypot(v.x(), v.y()) > inner_radius(s) - 0.002 || v.z() < z0 - 0.5 * d_max) ok = false;
      Aabb grown = p.bounds();
      grown.lo.array() -= gap;
      grown.hi.array() += gap;
      for (size_t q = 0; ok && q < round.size(); ++q)
        if (grown.overlaps(round[q].bounds())) {
          Overlap ov;
          if (intersect(PolyhedronView::of(p), PolyhedronView::of(round[q]), ov)) ok = false;
        }
      if (!ok) {
        ++misses;
        continue;
      }
      misses = 0;
      ++next;
      round.push_back(std::move(p));
    }
    for (const auto& p : round) sim.world().add(make_body(p, dev.rock, BodyKind::dynamic, s.rock.density_kg_m3));
    placed += static_cast<int>(round.size());
    ++rounds;
    steps += settle(sim, s, 0.1);
  }
  const int before_trim = sim.world().dynamic_count();
  const double H = s.sample_height_m;
  sim.world().remove_if([&](const Body& b) { return b.dynamic() && b.x.z() > H; });
  const std::int64_t deposit_steps = steps;
  const double deposit_dt = sim.world().dt_s;
  // The trimmed pack settles once more with the real materials (stiffer, rougher than while filling).
  World real;
  const Device dev_real = add_device(real, s);
  for (const Body& b : sim.world().bodies)
    if (b.dynamic()) real.add(make_body(world_polyhedron(b), dev_real.rock, BodyKind::dynamic, s.rock.density_kg_m3));
  // Its contacts start with the filling's overlaps; the ledger counts their elastic energy (k_v V² / 2A)
  // from the first step, so the blow-up guard stays on.
  const EngineSettings resettle = engine(s, s.deposit_damping);
  Simulation final_sim(std::move(real), resettle);
  steps += settle(final_sim, s, 0.05);
  io::ShapeSet pack;
  pack.provenance = io::make_provenance();
  pack.provenance["source"] = "ballast hummel filling";
  pack.provenance["settings"] = to_json(s);
  int k = 0;
  double solid = 0.0;
  for (const Body& b : final_sim.world().bodies)
    if (b.dynamic()) {
      io::ShapeEntry e;
      e.name = "rock_" + std::to_string(k++);
      e.shape = world_polyhedron(b);
      solid += e.shape.volume();
      pack.shapes.push_back(std::move(e));
    }
  fs::create_directories(dir);
  io::write_shape_set(pack, dir + "/pack.shapes.json");
  std::vector<io::YadeBody> yb;
  for (size_t i = 0; i < pack.shapes.size(); ++i) yb.push_back({static_cast<int>(i), pack.shapes[i].shape});
  io::write_yade_text(yb, dir + "/pack.txt");
  if (summary) {
    const double area = 0.5 * s.tube_segments * s.tube_corner_radius_m * s.tube_corner_radius_m * std::sin(2.0 * M_PI / s.tube_segments);
    (*summary) = {{"rounds", rounds},
                  {"rocks_placed", placed},
                  {"rocks_before_trim", before_trim},
                  {"rocks_in_sample", pack.shapes.size()},
                  {"largest_rock_diameter_m", d_max},
                  {"placement", "random sequential, no overlap, inside the tube's inscribed circle"},
                  {"sample_mass_kg", solid * s.rock.density_kg_m3},
                  {"porosity_below_sample_height", 1.0 - solid / (area * H)},
                  {"steps", steps},
                  {"deposit_steps", deposit_steps},
                  {"deposit_dt_s", deposit_dt},
                  {"dt_s", final_sim.world().dt_s},
                  {"wall_s", seconds_since(t0)},
                  {"pack_files", {"pack.shapes.json", "pack.txt"}}};
  }
  // The pack as the file holds it, so that loading it again (--pack) repeats these runs bit for bit.
  return io::read_shape_set(dir + "/pack.shapes.json");
}

nlohmann::json load_hummel(const io::ShapeSet& pack, const HummelSettings& s, const std::string& dir,
                           const nlohmann::json& fill_summary) {
  validate(s);
  if (pack.shapes.empty()) throw SimError("loading: the pack is empty");
  nlohmann::json series = nlohmann::json::array();
  struct Curve {
    double peak;
    std::vector<double> d, f, bd, bf;
    std::vector<double> psd_before, psd_after;
    std::string before_svg, peak_svg;
  };
  std::vector<Curve> curves;
  for (double peak : s.peak_forces_N) {
    const auto t0 = Clock::now();
    const std::string sub = dir + "/peak_" + kn_label(peak) + "kN";
    fs::create_directories(sub);
    if (s.vtk) fs::create_directories(sub + "/vtk");
    World w;
    const Device dev = add_device(w, s);
    for (const auto& e : pack.shapes) w.add(make_body(e.shape, dev.rock, BodyKind::dynamic, s.rock.density_kg_m3));
    double top = -1e300;
    for (size_t i = 0; i < w.bodies.size(); ++i)
      if (w.bodies[i].dynamic()) top = std::max(top, w.placements[i].bounds.hi.z());
    const int plate = w.add(make_body(plate_polyhedron(s, top + 0.001), dev.steel, BodyKind::driven, 0.0));
    std::vector<BreakEvent> events;
    Simulation sim(std::move(w), engine(s, s.load_damping));
    if (s.crushing) sim.insert_before("integrate", make_crushing(s.crush, &events));
    const Sample before = sample_of(sim.world());
    Curve c;
    c.peak = peak;
    c.psd_before = passing_percent(before);
    c.before_svg = sample_svg(sim.world(), 320, "sample before loading");
    FrameList frames;
    auto frame = [&] {
      if (s.vtk) write_bodies_frame(sim.world(), sub + "/vtk", frames);
    };
    frame();
    Body* P = &sim.world().bodies[plate];
    const double z0 = P->x.z();
    const double z_floor = 0.5 * s.plate_thickness_m + 0.1 * s.sample_height_m;  // the plate's centre may not go lower
    std::string rows = "displacement_m,force_N,phase,broken,time_s\n";
    bool unloading = false;
    double f_peak = 0.0, d_max = 0.0, work_load = 0.0, work_unload = 0.0, d_prev = 0.0, f_prev = 0.0, d_perm = 0.0;
    std::int64_t k = 0;
    for (;; ++k) {
      P = nullptr;
      for (Body& b : sim.world().bodies)
        if (b.kind == BodyKind::driven) P = &b;
      const double d = z0 - P->x.z(), f = P->force.z();
      if (k > 0) (unloading ? work_unload : work_load) += 0.5 * (f + f_prev) * (d - d_prev);
      d_prev = d;
      f_prev = f;
      f_peak = std::max(f_peak, f);
      d_max = std::max(d_max, d);
      if (!unloading && f >= peak) {
        unloading = true;
        c.peak_svg = sample_svg(sim.world(), 320, "sample at peak");
        frame();
      }
      if (unloading && f <= 0.0) {
        d_perm = d;
        break;
      }
      if (!unloading && P->x.z() < z_floor) {
        std::ostringstream m;
        m.precision(4);
        m << "peak force " << peak / 1000.0 << " kN cannot be reached before the plate meets the base (reached "
          << f_peak / 1000.0 << " kN at " << 1e3 * d << " mm)";
        throw SimError(m.str());
      }
      P->v = Vec3(0, 0, unloading ? s.plate_speed_m_s : -s.plate_speed_m_s);
      if (k % s.record_every == 0) {
        std::ostringstream r;
        r.precision(10);
        r << d << ',' << f << ',' << (unloading ? "unload" : "load") << ',' << events.size() << ',' << sim.world().time_s << '\n';
        rows += r.str();
        c.d.push_back(d);
        c.f.push_back(f);
      }
      const size_t n_ev = events.size();
      sim.step();
      for (size_t e = n_ev; e < events.size(); ++e) {
        c.bd.push_back(d);
        c.bf.push_back(f);
      }
    }
    frame();
    const Sample after = sample_of(sim.world());
    c.psd_after = passing_percent(after);
    io::write_file_atomically(sub + "/force_displacement.csv", [&](std::ostream& os) { os << rows; });
    io::write_file_atomically(sub + "/psd.csv", [&](std::ostream& os) {
      os << "sieve_mm,passing_before_percent,passing_after_percent\n";
      for (size_t i = 0; i < kSieves_mm.size(); ++i) os << kSieves_mm[i] << ',' << c.psd_before[i] << ',' << c.psd_after[i] << '\n';
    });
    io::write_file_atomically(sub + "/events.csv", [&](std::ostream& os) {
      os << "time_s,step,parent,fragments,parent_volume_m3,von_mises_Pa,strength_Pa\n";
      os.precision(10);
      for (const BreakEvent& e : events) {
        os << e.time_s << ',' << e.step << ',' << e.parent << ',';
        for (size_t j = 0; j < e.fragments.size(); ++j) os << (j ? " " : "") << e.fragments[j];
        os << ',' << e.parent_volume_m3 << ',' << e.von_mises_Pa << ',' << e.strength_Pa << '\n';
      }
    });
    if (s.vtk) io::write_pvd(frames, sub + "/vtk/bodies.pvd");
    nlohmann::json r = {{"peak_force_target_N", peak},
                        {"peak_force_N", f_peak},
                        {"max_displacement_m", d_max},
                        {"permanent_displacement_m", d_perm},
                        {"breaks", events.size()},
                        {"rocks_before", before.sieve_m.size()},
                        {"rocks_after", after.sieve_m.size()},
                        {"mass_before_kg", before.total_kg},
                        {"mass_after_kg", after.total_kg},
                        {"loading_work_J", work_load},
                        {"unloading_work_J", work_unload},
                        {"steps", sim.world().step},
                        {"dt_s", sim.world().dt_s},
                        {"wall_s", seconds_since(t0)},
                        {"notices", sim.notices()}};
    nlohmann::json full = {{"tool", "ballast hummel"}, {"tool_version", BALLAST_VERSION}, {"settings", to_json(s)},
                           {"filling", fill_summary}, {"result", r}};
    io::write_file_atomically(sub + "/summary.json", [&](std::ostream& os) { os << full.dump(2) << '\n'; });
    r["directory"] = fs::path(sub).filename().string();
    series.push_back(r);
    curves.push_back(std::move(c));
  }

  // The report over the series.
  report::Plot fd;
  fd.title = "Hummel test: force on the plate";
  fd.xlabel = "plate displacement (mm)";
  fd.ylabel = "force (kN)";
  fd.width_px = 640;
  fd.height_px = 380;
  const char* colours[] = {"#1f77b4", "#2ca02c", "#9467bd", "#8c564b", "#e377c2"};
  for (size_t i = 0; i < curves.size(); ++i) {
    report::Series sr;
    sr.title = "peak " + kn_label(curves[i].peak) + " kN";
    sr.color = colours[i % 5];
    for (size_t j = 0; j < curves[i].d.size(); ++j) {
      sr.x.push_back(1e3 * curves[i].d[j]);
      sr.y.push_back(1e-3 * curves[i].f[j]);
    }
    fd.series.push_back(sr);
    if (!curves[i].bd.empty()) {
      report::Series b;
      b.title = "breaks (" + kn_label(curves[i].peak) + " kN)";
      b.style = report::Series::Style::points;
      b.color = "#d62728";
      for (size_t j = 0; j < curves[i].bd.size(); ++j) {
        b.x.push_back(1e3 * curves[i].bd[j]);
        b.y.push_back(1e-3 * curves[i].bf[j]);
      }
      fd.series.push_back(b);
    }
  }
  report::Plot psd;
  psd.title = "Particle size distribution";
  psd.xlabel = "sieve aperture (mm)";
  psd.ylabel = "mass passing (%)";
  psd.log_x = true;
  psd.width_px = 640;
  psd.height_px = 380;
  {
    report::Series b;
    b.title = "before loading";
    b.style = report::Series::Style::linespoints;
    b.color = "#7f7f7f";
    b.x = kSieves_mm;
    b.y = curves.front().psd_before;
    psd.series.push_back(b);
    for (size_t i = 0; i < curves.size(); ++i) {
      report::Series a;
      a.title = "after " + kn_label(curves[i].peak) + " kN";
      a.style = report::Series::Style::linespoints;
      a.color = colours[i % 5];
      a.x = kSieves_mm;
      a.y = curves[i].psd_after;
      psd.series.push_back(a);
    }
  }
  const auto svgs = report::render_svgs({fd, psd});
  std::ostringstream body;
  body << "<h1>Hummel test</h1><p>Decagonal tube of facets, sample trimmed at "
       << 1e3 * s.sample_height_m << " mm, plate at " << s.plate_speed_m_s << " m/s, crushing "
       << (s.crushing ? "on (" + std::string(to_string(s.crush.criterion)) + " criterion)" : std::string("off"))
       << ". Filling: " << fill_summary.value("rocks_in_sample", 0) << " rocks in " << fill_summary.value("rounds", 0)
       << " rounds, porosity " << fill_summary.value("porosity_below_sample_height", 0.0) << ".</p>";
  std::vector<std::vector<std::string>> table;
  for (const auto& r : series) {
    auto num = [](double v, int p) {
      std::ostringstream o;
      o.precision(p);
      o << v;
      return o.str();
    };
    table.push_back({num(1e-3 * r["peak_force_target_N"].get<double>(), 4), num(1e-3 * r["peak_force_N"].get<double>(), 4),
                     num(1e3 * r["max_displacement_m"].get<double>(), 4), num(1e3 * r["permanent_displacement_m"].get<double>(), 4),
                     std::to_string(r["breaks"].get<int>()), num(r["loading_work_J"].get<double>(), 4),
                     num(r["wall_s"].get<double>(), 3),
                     "<a href=\"" + r["directory"].get<std::string>() + "/summary.json\">" + r["directory"].get<std::string>() + "</a>"});
  }
  body << report::html_table({"peak target (kN)", "peak reached (kN)", "max displacement (mm)", "permanent (mm)", "breaks",
                              "loading work (J)", "wall (s)", "outputs"},
                             table, false);
  body << "<h2>Force and displacement</h2>" << svgs[0] << "<h2>Particle size distribution</h2>" << svgs[1];
  body << "<h2>The sample</h2><div style=\"display:flex;gap:2em;flex-wrap:wrap\"><figure>" << curves.front().before_svg
       << "<figcaption>before loading (side view)</figcaption></figure>";
  if (!curves.back().peak_svg.empty())
    body << "<figure>" << curves.back().peak_svg << "<figcaption>at the peak of " << kn_label(curves.back().peak)
         << " kN</figcaption></figure>";
  body << "</div><h2>Settings</h2><pre>" << report::html_escape(to_json(s).dump(2)) << "</pre>";
  const std::string page = report::html_page("Hummel test", body.str());
  io::write_file_atomically(dir + "/report.html", [&](std::ostream& os) { os << page; });
  nlohmann::json out = {{"tool", "ballast hummel"}, {"tool_version", BALLAST_VERSION}, {"settings", to_json(s)},
                        {"filling", fill_summary}, {"series", series}};
  io::write_file_atomically(dir + "/summary.json", [&](std::ostream& os) { os << out.dump(2) << '\n'; });
  return out;
}

}  // namespace ballast::sim
