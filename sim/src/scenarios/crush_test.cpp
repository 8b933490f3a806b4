#include "ballast/sim/scenarios/crush_test.h"

#include <chrono>
#include <cmath>
#include <filesystem>
#include <sstream>

#include "ballast/shape/io/atomic_file.h"
#include "ballast/shape/io/vtk.h"
#include "ballast/shape/report/plot.h"
#include "ballast/sim/scene.h"
#include "ballast/sim/sim_error.h"
#include "ballast/sim/stages.h"
#include "ballast/sim/vtk_frames.h"

namespace ballast::sim {
namespace {

namespace fs = std::filesystem;

ConvexPolyhedron box_at(const Vec3& lo, const Vec3& hi) {
  std::vector<Plane> p{{Vec3::UnitX(), hi.x()},  {-Vec3::UnitX(), -lo.x()}, {Vec3::UnitY(), hi.y()},
                       {-Vec3::UnitY(), -lo.y()}, {Vec3::UnitZ(), hi.z()},  {-Vec3::UnitZ(), -lo.z()}};
  return ConvexPolyhedron::from_halfspaces(p);
}

struct Row {
  double d, f, t;
  const char* phase;
  int fragments;
};

}  // namespace

void validate(const CrushTestSettings& s) {
  if (!(s.plate_speed_m_s > 0.0)) throw SimError("plate speed: expected a positive speed in m/s");
  if (!(s.max_displacement_m >= 0.0)) throw SimError("max displacement: expected a positive length in m (0: 60 % of the rock's height)");
  if (!(s.max_force_N >= 0.0)) throw SimError("max force: expected a non-negative force in N (0: unused)");
  if (!(s.hold_s >= 0.0)) throw SimError("hold: expected a non-negative time in s");
  if (s.hold_s > 0.0 && !(s.max_force_N > 0.0)) throw SimError("hold: needs a max force to hold");
  if (!(s.damping >= 0.0 && s.damping < 1.0)) throw SimError("damping: expected a factor from 0 to below 1");
  if (s.record_every < 1) throw SimError("record every: expected a positive number of steps");
  validate(s.crush);
}

nlohmann::json to_json(const CrushTestSettings& s) {
  auto mat = [](const Material& m) {
    return nlohmann::json{{"name", m.name},     {"density_kg_m3", m.density_kg_m3}, {"kv_N_m3", m.kv_N_m3},
                          {"ks_N_m", m.ks_N_m}, {"friction_deg", m.friction_deg},   {"crushable", m.crushable}};
  };
  return {{"plate_speed_m_s", s.plate_speed_m_s},
          {"max_displacement_m", s.max_displacement_m},
          {"max_force_N", s.max_force_N},
          {"hold_s", s.hold_s},
          {"damping", s.damping},
          {"dt_safety", s.dt_safety},
          {"settle_s", s.settle_s},
          {"rock", mat(s.rock)},
          {"plate_and_base", mat(s.steel)},
          {"pair_rule", "k in series, smaller friction angle"},
          {"crushing",
           {{"criterion", to_string(s.crush.criterion)},
            {"f0_Pa_m", s.crush.f0_Pa_m},
            {"f0_note", "f_t = f0 / r_eq with r_eq in m; Yade's strength in Pa*mm = 1000 f0"},
            {"min_r_eq_m", s.crush.min_r_eq_m},
            {"every_steps", s.crush.every},
            {"weibull", {{"sigma0_Pa", s.crush.weibull_sigma0_Pa}, {"V0_m3", s.crush.weibull_V0_m3}, {"m", s.crush.weibull_m}, {"seed", s.crush.seed}}},
            {"mohr_coulomb", {{"c0_Pa_m", s.crush.mc_c0_Pa_m}, {"phi_deg", s.crush.mc_phi_deg}}},
            {"stress_sign", "tension positive: sigma = (1/V) sum sym(f x (c - x))"}}},
          {"record_every_steps", s.record_every}};
}

nlohmann::json run_crush_test(const ConvexPolyhedron& input, const CrushTestSettings& settings, const std::string& out) {
  validate(settings);
  CrushTestSettings s = settings;
  if (s.max_displacement_m == 0.0) s.max_displacement_m = 0.6 * input.bounds().size().z();
  const auto t0 = std::chrono::steady_clock::now();
  World w;
  const int rock_m = w.materials.add(s.rock, "rock");
  const int steel_m = w.materials.add(s.steel, "steel");
  const Aabb b0 = input.bounds();
  const ConvexPolyhedron rock = input.translated(Vec3(-0.5 * (b0.lo.x() + b0.hi.x()), -0.5 * (b0.lo.y() + b0.hi.y()), -b0.lo.z()));
  const double size = rock.bounds().size().maxCoeff();
  const int rock_index = w.add(make_body(rock, rock_m, BodyKind::dynamic, s.rock.density_kg_m3));
  add_wall_facets(w, square_facets(Vec3::Zero(), Vec3::UnitZ(), 20.0 * size), steel_m, 0.5 * size);
  const double top = rock.bounds().hi.z();
  const int plate = w.add(make_body(box_at(Vec3(-5.0 * size, -5.0 * size, top), Vec3(5.0 * size, 5.0 * size, top + 0.3 * size)),
                                    steel_m, BodyKind::driven, 0.0));
  (void)rock_index;
  EngineSettings es;
  es.damping = s.damping;
  es.dt_safety = s.dt_safety;
  std::vector<BreakEvent> events;
  Simulation sim(std::move(w), es);
  sim.insert_before("integrate", make_crushing(s.crush, &events));

  fs::create_directories(out);
  if (s.vtk) fs::create_directories(out + "/vtk");
  FrameList frames;
  auto frame = [&] {
    if (s.vtk) write_bodies_frame(sim.world(), out + "/vtk", frames);
  };

  auto plate_body = [&]() -> Body& {
    for (Body& b : sim.world().bodies)
      if (b.kind == BodyKind::driven) return b;
    throw SimError("crush test: the plate is gone");
  };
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
  const double z0 = plate_body().x.z();
  frame();

  std::vector<Row> rows;
  std::vector<std::pair<double, double>> break_points;
  const char* phase = "load";
  double peak = 0.0, d_max = 0.0, hold_until = 0.0;
  size_t seen_events = 0;
  const std::int64_t max_steps = static_cast<std::int64_t>(
      50.0 * (2.0 * s.max_displacement_m / s.plate_speed_m_s + s.hold_s) / sim.world().dt_s + 1e5);
  std::int64_t k = 0;
  for (;; ++k) {
    if (k > max_steps) throw SimError("crush test: did not finish within " + std::to_string(max_steps) + " steps");
    Body& p = plate_body();
    const double d = z0 - p.x.z();
    const double f = p.force.z();  // force of the rock on the plate, up = compression
    const std::string ph = phase;
    if (ph == "load") {
      p.v = Vec3(0, 0, -s.plate_speed_m_s);
      if (d >= s.max_displacement_m || (s.max_force_N > 0.0 && f >= s.max_force_N)) {
        if (s.hold_s > 0.0) {
          phase = "hold";
          hold_until = sim.world().time_s + s.hold_s;
        } else {
          phase = "unload";
        }
      }
    } else if (ph == "hold") {
      // Servo on the plate force: closes at most at the loading speed.
      const double e = (s.max_force_N - f) / s.max_force_N;
      p.v = Vec3(0, 0, -s.plate_speed_m_s * std::clamp(4.0 * e, -1.0, 1.0));
      if (sim.world().time_s >= hold_until) phase = "unload";
    } else {
      p.v = Vec3(0, 0, s.plate_speed_m_s);
      if (f <= 0.0 && d < d_max) break;
    }
    peak = std::max(peak, f);
    d_max = std::max(d_max, d);
    if (k % s.record_every == 0) rows.push_back({d, f, sim.world().time_s, phase, sim.world().dynamic_count()});
    sim.step();
    if (events.size() > seen_events) {
      const Body& q = plate_body();
      for (; seen_events < events.size(); ++seen_events) break_points.push_back({z0 - q.x.z(), f});
      rows.push_back({z0 - q.x.z(), f, sim.world().time_s, phase, sim.world().dynamic_count()});
      if (s.vtk_every == 0) frame();
    }
    if (s.vtk_every > 0 && sim.world().step % s.vtk_every == 0) frame();
  }
  frame();
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  io::write_file_atomically(out + "/force_displacement.csv", [&](std::ostream& os) {
    os << "displacement_m,force_N,phase,time_s,fragments\n";
    os.precision(10);
    for (const Row& r : rows) os << r.d << ',' << r.f << ',' << r.phase << ',' << r.t << ',' << r.fragments << '\n';
  });
  io::write_file_atomically(out + "/events.csv", [&](std::ostream& os) {
    os << "time_s,step,displacement_m,force_N,parent,fragments,fragment_volumes_m3,parent_volume_m3,parent_r_eq_m,"
          "von_mises_Pa,strength_Pa,sigma_I_Pa,sigma_II_Pa,sigma_III_Pa\n";
    os.precision(10);
    for (size_t i = 0; i < events.size(); ++i) {
      const BreakEvent& e = events[i];
      os << e.time_s << ',' << e.step << ',' << break_points[i].first << ',' << break_points[i].second << ',' << e.parent << ',';
      for (size_t j = 0; j < e.fragments.size(); ++j) os << (j ? " " : "") << e.fragments[j];
      os << ',';
      for (size_t j = 0; j < e.fragment_volumes_m3.size(); ++j) os << (j ? " " : "") << e.fragment_volumes_m3[j];
      os << ',' << e.parent_volume_m3 << ',' << e.parent_r_eq_m << ',' << e.von_mises_Pa << ',' << e.strength_Pa << ','
         << e.principal_Pa.x() << ',' << e.principal_Pa.y() << ',' << e.principal_Pa.z() << '\n';
    }
  });
  if (s.vtk && !frames.empty()) io::write_pvd(frames, out + "/vtk/bodies.pvd");
  if (s.plot) {
    report::Plot pl;
    pl.title = "Single-rock crush test";
    pl.xlabel = "plate displacement (mm)";
    pl.ylabel = "force on the plate (kN)";
    report::Series curve;
    curve.title = "force";
    for (const Row& r : rows) {
      curve.x.push_back(1e3 * r.d);
      curve.y.push_back(1e-3 * r.f);
    }
    report::Series br;
    br.title = "break";
    br.style = report::Series::Style::points;
    br.color = "#d62728";
    for (auto [d, f] : break_points) {
      br.x.push_back(1e3 * d);
      br.y.push_back(1e-3 * f);
    }
    pl.series.push_back(curve);
    if (!br.x.empty()) pl.series.push_back(br);
    const std::string svg = report::render_svg(pl);
    io::write_file_atomically(out + "/force_displacement.svg", [&](std::ostream& os) { os << svg; });
  }
  nlohmann::json sum;
  sum["tool"] = "ballast crush-test";
  sum["tool_version"] = BALLAST_VERSION;
  sum["settings"] = to_json(s);
  sum["units"] = "SI; displacement = plate travel from touching the rock, force = on the plate (compression positive)";
  sum["rock"] = {{"volume_m3", rock.volume()}, {"r_eq_m", rock.r_eq()}, {"faces", rock.num_faces()},
                 {"mass_kg", s.rock.density_kg_m3 * rock.volume()},
                 {"strength_Pa", s.crush.criterion == CrushCriterion::seed ? nlohmann::json(s.crush.f0_Pa_m / rock.r_eq()) : nlohmann::json(nullptr)}};
  sum["dt_s"] = sim.world().dt_s;
  sum["steps"] = sim.world().step;
  sum["peak_force_N"] = peak;
  sum["max_displacement_m"] = d_max;
  sum["breaks"] = events.size();
  sum["fragments_final"] = sim.world().dynamic_count();
  double vol = 0.0;
  for (const Body& b : sim.world().bodies)
    if (b.dynamic()) vol += b.shape->local.volume();
  sum["volume_final_m3"] = vol;
  sum["volume_relative_change"] = (vol - rock.volume()) / rock.volume();
  sum["wall_s"] = wall;
  sum["notices"] = sim.notices();
  io::write_file_atomically(out + "/summary.json", [&](std::ostream& os) { os << sum.dump(2) << '\n'; });
  return sum;
}

}  // namespace ballast::sim
