// Filling the Hummel tube: random sequential placement in rounds, deposition, trimming at the sample
// height, a last settling with the real materials (hummel.h).
#include <algorithm>
#include <chrono>
#include <sstream>

#include "ballast/shape/random_shapes.h"
#include "ballast/sim/sim_error.h"
#include "hummel_device.h"

namespace ballast::sim {
namespace {

using namespace hummel_detail;
using Clock = std::chrono::steady_clock;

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

// A rock exactly as a .shapes.json of it reads back (the reader rebuilds it from its vertices and
// faces), so that loading the saved pack again repeats a run bit for bit.
ConvexPolyhedron as_stored(const ConvexPolyhedron& p) { return ConvexPolyhedron::from_mesh(p.vertices(), p.faces()); }

// The rocks of `w` as a pack (each as_stored), with its provenance; `solid` (if given) gets their volume
// before the round-off.
io::ShapeSet stored_pack(const World& w, const HummelSettings& s, const std::string& source, double* solid = nullptr) {
  io::ShapeSet pack;
  pack.provenance = io::make_provenance();
  pack.provenance["source"] = source;
  pack.provenance["settings"] = to_json(s);
  int k = 0;
  for (const Body& b : w.bodies)
    if (b.dynamic()) {
      io::ShapeEntry e;
      e.name = "rock_" + std::to_string(k++);
      e.shape = world_polyhedron(b);
      if (solid) *solid += e.shape.volume();
      e.shape = as_stored(e.shape);
      pack.shapes.push_back(std::move(e));
    }
  return pack;
}

}  // namespace

HummelPack deposit_hummel(const std::vector<ConvexPolyhedron>& rocks, const HummelSettings& s, const Observers& observers) {
  validate(s);
  if (rocks.empty()) throw InputError("filling: the shape set is empty");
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
    throw InputError(m.str());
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
  Simulation sim(std::move(w), hummel_engine(s, s.deposit_damping));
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
      throw InputError("filling: the tube (tube_height_m) is too short for another fill round above the pack");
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
    for (RunObserver* ob : observers) ob->stage(sim, "fill round " + std::to_string(rounds));
    steps += settle(sim, s, 0.1);
  }
  const int before_trim = sim.world().dynamic_count();
  const double H = s.sample_height_m;
  sim.world().remove_if([&](const Body& b) { return b.dynamic() && b.x.z() > H; });
  HummelPack out;
  out.pack = stored_pack(sim.world(), s, "ballast hummel filling: the trimmed deposit, before the last settling");
  out.filling = {{"rounds", rounds},
                 {"rocks_placed", placed},
                 {"rocks_before_trim", before_trim},
                 {"rocks_in_sample", out.pack.shapes.size()},
                 {"largest_rock_diameter_m", d_max},
                 {"placement", "random sequential, no overlap, inside the tube's inscribed circle"},
                 {"deposit_steps", steps},
                 {"deposit_dt_s", sim.world().dt_s},
                 {"deposit_wall_s", std::chrono::duration<double>(Clock::now() - t0).count()}};
  return out;
}

HummelPack settle_hummel(const io::ShapeSet& deposit, const HummelSettings& s, const Observers& observers) {
  validate(s);
  if (deposit.shapes.empty()) throw InputError("settling: the deposit holds no rock");
  const auto t0 = Clock::now();
  World real;
  const Device dev_real = add_device(real, s);
  for (const auto& e : deposit.shapes) real.add(make_body(e.shape, dev_real.rock, BodyKind::dynamic, s.rock.density_kg_m3));
  // Its contacts start with the filling's overlaps; the ledger counts their elastic energy (k_v V² / 2A)
  // from the first step, so the blow-up guard stays on.
  Simulation final_sim(std::move(real), hummel_engine(s, s.deposit_damping));
  for (RunObserver* ob : observers) ob->stage(final_sim, "settle");
  const std::int64_t steps = settle(final_sim, s, 0.05);
  HummelPack out;
  double solid = 0.0;
  out.pack = stored_pack(final_sim.world(), s, "ballast hummel filling", &solid);
  const double area = 0.5 * s.tube_segments * s.tube_corner_radius_m * s.tube_corner_radius_m * std::sin(2.0 * M_PI / s.tube_segments);
  out.filling = {{"rocks_in_sample", out.pack.shapes.size()},
                 {"sample_mass_kg", solid * s.rock.density_kg_m3},
                 {"porosity_below_sample_height", 1.0 - solid / (area * s.sample_height_m)},
                 {"settle_steps", steps},
                 {"dt_s", final_sim.world().dt_s},
                 {"settle_wall_s", std::chrono::duration<double>(Clock::now() - t0).count()}};
  return out;
}

HummelPack fill_hummel(const std::vector<ConvexPolyhedron>& rocks, const HummelSettings& s, const Observers& observers) {
  const auto t0 = Clock::now();
  HummelPack d = deposit_hummel(rocks, s, observers);
  HummelPack out = settle_hummel(d.pack, s, observers);
  nlohmann::json f = d.filling;
  for (const auto& [key, v] : out.filling.items()) f[key] = v;
  f["steps"] = f["deposit_steps"].get<std::int64_t>() + f["settle_steps"].get<std::int64_t>();
  f["wall_s"] = std::chrono::duration<double>(Clock::now() - t0).count();
  out.filling = std::move(f);
  return out;
}

}  // namespace ballast::sim
