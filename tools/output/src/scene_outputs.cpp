#include "ballast/output/scene_outputs.h"

#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "ballast/output/vtk_frames.h"
#include "ballast/shape/io/atomic_file.h"
#include "ballast/shape/io/vtk.h"
#include "ballast/sim/checkpoint.h"

namespace ballast::output {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

std::string g17(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.17g", x);
  return buf;
}

// Lines between the centroids of bodies in real contact, with the contact force (N) and overlap.
void write_contact_vtp(const sim::World& w, const std::string& path) {
  io::write_file_atomically(path, [&](std::ostream& os) {
    std::vector<const sim::Contact*> real;
    for (const sim::Contact& c : w.contacts)
      if (c.real) real.push_back(&c);
    os << "<?xml version=\"1.0\"?>\n<VTKFile type=\"PolyData\" version=\"0.1\" byte_order=\"LittleEndian\">\n"
       << "<PolyData>\n<Piece NumberOfPoints=\"" << 2 * real.size() << "\" NumberOfLines=\"" << real.size() << "\">\n"
       << "<Points>\n<DataArray type=\"Float64\" NumberOfComponents=\"3\" format=\"ascii\">\n";
    os.precision(17);
    for (const sim::Contact* c : real) {
      const Vec3 &a = w.bodies[c->a].x, &b = w.bodies[c->b].x;
      os << a.x() << ' ' << a.y() << ' ' << a.z() << ' ' << b.x() << ' ' << b.y() << ' ' << b.z() << '\n';
    }
    os << "</DataArray>\n</Points>\n<Lines>\n<DataArray type=\"Int64\" Name=\"connectivity\" format=\"ascii\">\n";
    for (size_t i = 0; i < real.size(); ++i) os << 2 * i << ' ' << 2 * i + 1 << '\n';
    os << "</DataArray>\n<DataArray type=\"Int64\" Name=\"offsets\" format=\"ascii\">\n";
    for (size_t i = 0; i < real.size(); ++i) os << 2 * (i + 1) << '\n';
    os << "</DataArray>\n</Lines>\n<CellData Scalars=\"force_N\">\n"
       << "<DataArray type=\"Float64\" Name=\"force_N\" format=\"ascii\">\n";
    for (const sim::Contact* c : real) os << c->force_on_b.norm() << '\n';
    os << "</DataArray>\n<DataArray type=\"Float64\" Name=\"overlap_m3\" format=\"ascii\">\n";
    for (const sim::Contact* c : real) os << c->volume_m3 << '\n';
    os << "</DataArray>\n</CellData>\n</Piece>\n</PolyData>\n</VTKFile>\n";
  });
}

}  // namespace

SceneOutputs::SceneOutputs(const sim::Scene& scene, std::string dir, std::string restart_from, bool progress)
    : scene_(scene), dir_(std::move(dir)), restart_(std::move(restart_from)), fingerprint_(sim::scene_fingerprint(scene)),
      progress_(progress && isatty(2)) {}

void SceneOutputs::started(const sim::Simulation& sim) {
  const sim::World& w = sim.world();
  fs::create_directories(dir_);
  if (scene_.output.vtk) fs::create_directories(dir_ + "/vtk");
  header_ = "step,time_s,dt_s,kinetic_J,real_contacts,walls_fx_N,walls_fy_N,walls_fz_N";
  for (const sim::Body& b : w.bodies)
    if (b.kind == sim::BodyKind::driven) {
      driven_.push_back(b.id);
      const std::string p = "driven" + std::to_string(b.id);
      header_ += "," + p + "_fx_N," + p + "_fy_N," + p + "_fz_N," + p + "_z_m";
    }
  step0_ = w.step;
  dt0_ = w.dt_s;
  t0_ = last_print_ = Clock::now();
  // A restart into the folder of the run it continues keeps that run's rows up to the checkpoint's
  // step (the rows after it are those the restart writes again); its own first row is that step's,
  // written before the checkpoint, so it is not probed again (its contacts are not known until the
  // first step).
  std::ifstream old(dir_ + "/probes.csv");
  std::string line;
  if (!restart_.empty() && old && std::getline(old, line) && line == header_) {
    while (std::getline(old, line)) {
      const auto comma = line.find(',');
      if (comma == std::string::npos) break;
      std::int64_t step = 0;
      try {
        step = std::stoll(line.substr(0, comma));
      } catch (const std::exception&) {
        break;
      }
      if (step > w.step) break;
      rows_ += line + "\n";
      last_probe_ = step;
    }
  }
  if (last_probe_ != w.step) probe(sim);
  frame(w);
}

void SceneOutputs::probe(const sim::Simulation& sim) {
  const sim::World& w = sim.world();
  Vec3 walls = Vec3::Zero();
  for (const sim::Body& b : w.bodies)
    if (b.kind == sim::BodyKind::fixed) walls += b.force;
  const int real = sim.real_contacts();
  contacts_sum_ += real;
  ++samples_;
  std::ostringstream row;
  row << w.step << ',' << g17(w.time_s) << ',' << g17(w.dt_s) << ',' << g17(w.energy.kinetic_J) << ',' << real << ','
      << g17(walls.x()) << ',' << g17(walls.y()) << ',' << g17(walls.z());
  for (std::int64_t id : driven_) {
    const sim::Body* d = nullptr;
    for (const sim::Body& b : w.bodies)
      if (b.id == id) d = &b;
    if (d)
      row << ',' << g17(d->force.x()) << ',' << g17(d->force.y()) << ',' << g17(d->force.z()) << ',' << g17(d->x.z());
    else
      row << ",,,,";
  }
  rows_ += row.str() + "\n";
  last_probe_ = w.step;
}

void SceneOutputs::frame(const sim::World& w) {
  if (!scene_.output.vtk || w.step == last_frame_) return;
  last_frame_ = w.step;
  const std::string bodies = write_bodies_frame(w, dir_ + "/vtk", body_frames_);
  const std::string contacts = "contacts_" + bodies.substr(7);  // bodies_<step>.vtp -> contacts_<step>.vtp
  write_contact_vtp(w, dir_ + "/vtk/" + contacts);
  contact_frames_.push_back({w.time_s, contacts});
  if (walls_written_) return;
  std::vector<ConvexPolyhedron> walls;
  for (const sim::Body& b : w.bodies)
    if (b.facet) walls.push_back(sim::world_polyhedron(b));
  if (!walls.empty()) io::write_vtp(walls, dir_ + "/vtk/walls.vtp");
  walls_written_ = true;
}

void SceneOutputs::fill(const sim::Simulation& sim, const std::string& problem, bool running) {
  sim::SceneRun run;
  run.steps = sim.world().step - step0_;
  run.wall_s = std::chrono::duration<double>(Clock::now() - t0_).count();
  run.problem = problem;
  nlohmann::json s = sim::scene_summary(sim, run, step0_, dt0_);
  if (running) s["status"] = "running";
  s["tool"] = "ballast simulate";
  s["tool_version"] = BALLAST_VERSION;
  s["scene"] = scene_.path;
  s["scene_fingerprint"] = fingerprint_;
  s["restart_from"] = restart_.empty() ? nlohmann::json(nullptr) : nlohmann::json(restart_);
  s["settings"] = scene_.echo;
  s["mean_real_contacts"] = samples_ ? static_cast<double>(contacts_sum_) / static_cast<double>(samples_) : 0.0;
  s["conventions"] = {
      {"units", "SI: m, kg, s, N, J, Pa; angles in degrees in the scene"},
      {"forces", "probes give the force ON walls / driven bodies exerted by the rocks; z up, gravity along engine.gravity"},
      {"contact_law", "F_n from the overlap volume by the normal law (elastic: k_v V) at the overlap centroid, normal fitted "
                      "to the surface crossing (facet: its plane); incremental shear k_s, Coulomb cap F_n tan(phi); pair "
                      "stiffnesses in series unless a [[pair]] is given"},
      {"damping", "Cundall non-viscous: each force/torque component scaled by (1 - damping sign(F v))"},
      {"time_step", "leap-frog; checked every dt_check_every steps against each body's critical step 2 / omega_max "
                    "(its 6-DOF modes on the stiffness k_v A, k_s and patch tilt of its contacts)"},
      {"threads", "results are identical for any thread count (fixed summation order)"}};
  summary_ = std::move(s);
}

void SceneOutputs::flush(const sim::World& w, bool checkpoint) {
  io::write_file_atomically(dir_ + "/probes.csv", [&](std::ostream& os) { os << header_ << '\n' << rows_; });
  if (scene_.output.vtk && !body_frames_.empty()) {
    io::write_pvd(body_frames_, dir_ + "/vtk/bodies.pvd");
    io::write_pvd(contact_frames_, dir_ + "/vtk/contacts.pvd");
  }
  if (checkpoint) sim::write_checkpoint(w, dir_ + "/checkpoint.bin", fingerprint_);
  io::write_file_atomically(dir_ + "/summary.json", [&](std::ostream& os) { os << summary_.dump(2) << '\n'; });
}

void SceneOutputs::stepped(const sim::Simulation& sim) {
  const sim::World& w = sim.world();
  if (w.step % scene_.output.probe_every == 0) probe(sim);
  if (scene_.output.vtk_every > 0 && w.step % scene_.output.vtk_every == 0) frame(w);
  if (scene_.output.checkpoint_every > 0 && w.step % scene_.output.checkpoint_every == 0) {
    fill(sim, "", true);
    flush(w, true);
  }
  if (progress_) {
    const auto now = Clock::now();
    if (now - last_print_ > std::chrono::milliseconds(500)) {
      last_print_ = now;
      const double el = std::chrono::duration<double>(now - t0_).count();
      const auto& end = scene_.end;
      const double frac = end.steps > 0 ? double(w.step - step0_) / double(end.steps - step0_)
                          : end.end_time_s > 0 ? w.time_s / end.end_time_s
                                               : -1.0;
      std::fprintf(stderr, "\rsimulate: step %lld  t = %.4g s  KE = %.3g J", static_cast<long long>(w.step), w.time_s,
                   w.energy.kinetic_J);
      if (frac > 0) std::fprintf(stderr, "  ETA %.0f s   ", el * (1.0 - frac) / frac);
      std::fflush(stderr);
    }
  }
}

void SceneOutputs::ended(const sim::Simulation& sim, const std::string& problem) {
  if (progress_) std::fprintf(stderr, "\n");
  if (problem.empty() && last_probe_ != sim.world().step) probe(sim);
  frame(sim.world());
  fill(sim, problem, false);
  flush(sim.world(), true);
}

}  // namespace ballast::output
