#include "ballast/sim/run_scene.h"

#include <omp.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <sstream>

#include "ballast/shape/io/atomic_file.h"
#include "ballast/shape/io/vtk.h"
#include "ballast/sim/checkpoint.h"
#include "ballast/sim/sim_error.h"
#include "ballast/sim/vtk_frames.h"

namespace ballast::sim {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

std::string g17(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.17g", x);
  return buf;
}

// Lines between the centroids of bodies in real contact, with the contact force (N) and overlap.
void write_contact_vtp(const World& w, const std::string& path) {
  io::write_file_atomically(path, [&](std::ostream& os) {
    std::vector<const Contact*> real;
    for (const Contact& c : w.contacts)
      if (c.real) real.push_back(&c);
    os << "<?xml version=\"1.0\"?>\n<VTKFile type=\"PolyData\" version=\"0.1\" byte_order=\"LittleEndian\">\n"
       << "<PolyData>\n<Piece NumberOfPoints=\"" << 2 * real.size() << "\" NumberOfLines=\"" << real.size() << "\">\n"
       << "<Points>\n<DataArray type=\"Float64\" NumberOfComponents=\"3\" format=\"ascii\">\n";
    os.precision(17);
    for (const Contact* c : real) {
      const Vec3 &a = w.bodies[c->a].x, &b = w.bodies[c->b].x;
      os << a.x() << ' ' << a.y() << ' ' << a.z() << ' ' << b.x() << ' ' << b.y() << ' ' << b.z() << '\n';
    }
    os << "</DataArray>\n</Points>\n<Lines>\n<DataArray type=\"Int64\" Name=\"connectivity\" format=\"ascii\">\n";
    for (size_t i = 0; i < real.size(); ++i) os << 2 * i << ' ' << 2 * i + 1 << '\n';
    os << "</DataArray>\n<DataArray type=\"Int64\" Name=\"offsets\" format=\"ascii\">\n";
    for (size_t i = 0; i < real.size(); ++i) os << 2 * (i + 1) << '\n';
    os << "</DataArray>\n</Lines>\n<CellData Scalars=\"force_N\">\n"
       << "<DataArray type=\"Float64\" Name=\"force_N\" format=\"ascii\">\n";
    for (const Contact* c : real) os << c->force_on_b.norm() << '\n';
    os << "</DataArray>\n<DataArray type=\"Float64\" Name=\"overlap_m3\" format=\"ascii\">\n";
    for (const Contact* c : real) os << c->volume_m3 << '\n';
    os << "</DataArray>\n</CellData>\n</Piece>\n</PolyData>\n</VTKFile>\n";
  });
}

class Outputs {
 public:
  Outputs(const Scene& sc, const RunOptions& opt, const World& w) : dir_(opt.out_dir), sc_(sc) {
    fs::create_directories(dir_);
    if (sc.output.vtk) fs::create_directories(dir_ + "/vtk");
    header_ = "step,time_s,dt_s,kinetic_J,real_contacts,walls_fx_N,walls_fy_N,walls_fz_N";
    for (const Body& b : w.bodies)
      if (b.kind == BodyKind::driven) {
        driven_.push_back(b.id);
        const std::string p = "driven" + std::to_string(b.id);
        header_ += "," + p + "_fx_N," + p + "_fy_N," + p + "_fz_N," + p + "_z_m";
      }
  }

  void probe(const Simulation& sim) {
    const World& w = sim.world();
    Vec3 walls = Vec3::Zero();
    for (const Body& b : w.bodies)
      if (b.kind == BodyKind::fixed) walls += b.force;
    const int real = sim.real_contacts();
    contacts_sum_ += real;
    ++samples_;
    std::ostringstream row;
    row << w.step << ',' << g17(w.time_s) << ',' << g17(w.dt_s) << ',' << g17(w.energy.kinetic_J) << ',' << real << ','
        << g17(walls.x()) << ',' << g17(walls.y()) << ',' << g17(walls.z());
    for (std::int64_t id : driven_) {
      const Body* d = nullptr;
      for (const Body& b : w.bodies)
        if (b.id == id) d = &b;
      if (d)
        row << ',' << g17(d->force.x()) << ',' << g17(d->force.y()) << ',' << g17(d->force.z()) << ',' << g17(d->x.z());
      else
        row << ",,,,";
    }
    rows_ += row.str() + "\n";
  }

  void frame(const World& w) {
    if (!sc_.output.vtk || w.step == last_frame_) return;
    last_frame_ = w.step;
    const std::string bodies = write_bodies_frame(w, dir_ + "/vtk", body_frames_);
    const std::string contacts = "contacts_" + bodies.substr(7);  // bodies_<step>.vtp -> contacts_<step>.vtp
    write_contact_vtp(w, dir_ + "/vtk/" + contacts);
    contact_frames_.push_back({w.time_s, contacts});
    if (walls_written_) return;
    std::vector<ConvexPolyhedron> walls;
    for (const Body& b : w.bodies)
      if (b.facet) walls.push_back(world_polyhedron(b));
    if (!walls.empty()) io::write_vtp(walls, dir_ + "/vtk/walls.vtp");
    walls_written_ = true;
  }

  void flush(const World& w, const nlohmann::json& summary, bool checkpoint) {
    io::write_file_atomically(dir_ + "/probes.csv", [&](std::ostream& os) { os << header_ << '\n' << rows_; });
    if (sc_.output.vtk && !body_frames_.empty()) {
      io::write_pvd(body_frames_, dir_ + "/vtk/bodies.pvd");
      io::write_pvd(contact_frames_, dir_ + "/vtk/contacts.pvd");
    }
    if (checkpoint) write_checkpoint(w, dir_ + "/checkpoint.bin");
    io::write_file_atomically(dir_ + "/summary.json", [&](std::ostream& os) { os << summary.dump(2) << '\n'; });
  }

  double mean_contacts() const { return samples_ ? static_cast<double>(contacts_sum_) / samples_ : 0.0; }

 private:
  std::string dir_;
  const Scene& sc_;
  std::string header_, rows_;
  std::vector<std::int64_t> driven_;
  std::vector<std::pair<double, std::string>> body_frames_, contact_frames_;
  std::int64_t last_frame_ = -1;
  bool walls_written_ = false;
  long long contacts_sum_ = 0, samples_ = 0;
};

bool finished(const Simulation& sim, const EndCondition& end) {
  const World& w = sim.world();
  if (end.steps > 0 && w.step >= end.steps) return true;
  if (end.end_time_s > 0.0 && w.time_s >= end.end_time_s - 1e-12 * end.end_time_s) return true;
  if (end.kinetic_below_J >= 0.0 && w.step >= std::max<std::int64_t>(end.min_steps, 1) &&
      w.energy.kinetic_J < end.kinetic_below_J)
    return true;
  return false;
}

}  // namespace

std::string initial_overlap_report(Simulation& sim, double max_rel) {
  sim.find_stage("detect contacts")->run(sim);
  const World& w = sim.world();
  std::ostringstream out;
  int listed = 0, count = 0;
  Overlap ov;
  for (const Contact& c : w.contacts) {
    const Body &A = w.bodies[c.a], &B = w.bodies[c.b];
    if (!intersect(w.placements[c.a].view(*A.shape), w.placements[c.b].view(*B.shape), ov)) continue;
    const double rel = ov.volume / std::min(A.shape->local.volume(), B.shape->local.volume());
    if (rel <= max_rel) continue;
    ++count;
    if (listed++ < 10) {
      out.precision(3);
      out << (listed > 1 ? "; " : "") << A.id << "-" << B.id << " (" << 100.0 * rel << " %)";
    }
  }
  if (!count) return "";
  std::ostringstream m;
  m.precision(3);
  m << count << " pair(s) of bodies overlap by more than " << 100.0 * max_rel
    << " % of the smaller volume at the start (max_initial_overlap): " << out.str() << (count > 10 ? "; ..." : "");
  return m.str();
}

nlohmann::json run_scene(Scene sc, const RunOptions& opt) {
  if (opt.out_dir.empty()) throw SimError("no output directory");
  if (opt.threads > 0) sc.engine.threads = opt.threads;
  if (sc.engine.threads > 0) omp_set_num_threads(sc.engine.threads);
  if (opt.steps >= 0) sc.end = EndCondition{opt.steps, 0.0, -1.0, 0};
  World world = opt.restart.empty() ? std::move(sc.world) : read_checkpoint(opt.restart);
  if (!opt.restart.empty() && world.dynamic_count() == 0) throw SimError(opt.restart + ": no dynamic bodies");
  Simulation sim(std::move(world), sc.engine);
  if (opt.restart.empty()) {
    const std::string overlaps = initial_overlap_report(sim, sc.max_initial_overlap);
    if (!overlaps.empty()) throw SimError(sc.path + ": " + overlaps);
  }
  Outputs out(sc, opt, sim.world());

  nlohmann::json summary;
  summary["tool"] = "ballast simulate";
  summary["tool_version"] = BALLAST_VERSION;
  summary["scene"] = sc.path;
  summary["restart_from"] = opt.restart.empty() ? nlohmann::json(nullptr) : nlohmann::json(opt.restart);
  summary["settings"] = sc.echo;
  summary["conventions"] = {
      {"units", "SI: m, kg, s, N, J, Pa; angles in degrees in the scene"},
      {"forces", "probes give the force ON walls / driven bodies exerted by the rocks; z up, gravity along engine.gravity"},
      {"contact_law", "F_n = k_v V_overlap at the overlap centroid, normal fitted to the surface crossing (facet: its plane); "
                      "incremental shear k_s, Coulomb cap F_n tan(phi); pair stiffnesses in series unless a [[pair]] is given"},
      {"damping", "Cundall non-viscous: each force/torque component scaled by (1 - damping sign(F v))"},
      {"time_step", "leap-frog; checked every dt_check_every steps against each body's critical step 2 / omega_max "
                    "(its 6-DOF modes on the stiffness k_v A, k_s and patch tilt of its contacts)"},
      {"threads", "results are identical for any thread count (fixed summation order)"}};
  const std::int64_t step0 = sim.world().step;
  const double dt0 = sim.world().dt_s;
  const bool tty = opt.progress && isatty(2);
  const auto t0 = Clock::now();
  auto last_print = t0;

  auto fill = [&](const std::string& status) {
    const World& w = sim.world();
    const double wall = std::chrono::duration<double>(Clock::now() - t0).count();
    const auto steps = w.step - step0;
    summary["status"] = status;
    summary["particles"] = w.dynamic_count();
    summary["bodies"] = w.bodies.size();
    summary["steps"] = steps;
    summary["step_total"] = w.step;
    summary["time_s"] = w.time_s;
    summary["wall_s"] = wall;
    summary["steps_per_s"] = wall > 0 ? steps / wall : 0.0;
    summary["threads"] = omp_get_max_threads();
    summary["mean_real_contacts"] = out.mean_contacts();
    summary["real_contacts_final"] = sim.real_contacts();
    summary["dt_s"] = {{"initial", dt0}, {"final", w.dt_s}, {"a_priori_critical", sim.a_priori_dt()},
                       {"contact_critical_last", std::isfinite(sim.contact_dt()) ? nlohmann::json(sim.contact_dt()) : nlohmann::json(nullptr)}};
    const auto& e = w.energy;
    summary["energy_J"] = {{"kinetic", e.kinetic_J},         {"potential_gravity", e.potential_J},
                           {"normal_elastic", e.normal_elastic_J}, {"shear_elastic", e.shear_elastic_J},
                           {"damping_dissipated", e.damping_J}, {"friction_dissipated", e.friction_J},
                           {"work_by_driven_bodies", e.driven_work_J}, {"initial_total", e.initial_total_J},
                           {"balance_residual_relative", e.residual()}};
    summary["notices"] = sim.notices();
  };

  try {
    out.probe(sim);
    out.frame(sim.world());
    while (!finished(sim, sc.end)) {
      sim.step();
      const World& w = sim.world();
      if (w.step % sc.output.probe_every == 0) out.probe(sim);
      if (sc.output.vtk_every > 0 && w.step % sc.output.vtk_every == 0) out.frame(w);
      if (sc.output.checkpoint_every > 0 && w.step % sc.output.checkpoint_every == 0) {
        fill("running");
        out.flush(w, summary, true);
      }
      if (tty) {
        const auto now = Clock::now();
        if (now - last_print > std::chrono::milliseconds(500)) {
          last_print = now;
          const double el = std::chrono::duration<double>(now - t0).count();
          const double frac = sc.end.steps > 0 ? double(w.step - step0) / double(sc.end.steps - step0)
                              : sc.end.end_time_s > 0 ? w.time_s / sc.end.end_time_s : -1.0;
          std::fprintf(stderr, "\rsimulate: step %lld  t = %.4g s  KE = %.3g J", static_cast<long long>(w.step), w.time_s,
                       w.energy.kinetic_J);
          if (frac > 0) std::fprintf(stderr, "  ETA %.0f s   ", el * (1.0 - frac) / frac);
          std::fflush(stderr);
        }
      }
    }
  } catch (const SimError& e) {
    if (tty) std::fprintf(stderr, "\n");
    fill(std::string("stopped: ") + e.what());
    out.flush(sim.world(), summary, true);
    throw RunStopped(std::string(e.what()) + " (state saved in " + opt.out_dir + "/checkpoint.bin)");
  }
  if (tty) std::fprintf(stderr, "\n");
  if (sim.world().step % sc.output.probe_every != 0) out.probe(sim);
  out.frame(sim.world());
  fill("finished");
  out.flush(sim.world(), summary, true);
  return summary;
}

}  // namespace ballast::sim
