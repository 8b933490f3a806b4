#include "ballast/sim/checkpoint.h"
#include "ballast/sim/fnv1a.h"

#include <cmath>
#include <cstring>
#include <map>
#include <sstream>

#include "ballast/shape/io/atomic_file.h"
#include "ballast/sim/mechanisms/catalogue.h"
#include "ballast/sim/sim_error.h"

namespace ballast::sim {
namespace {

constexpr char kMagic[] = "BALLAST-CHECKPOINT";

class Out {
 public:
  explicit Out(std::ostream& o) : o_(o) {}
  template <class T>
  void pod(const T& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    o_.write(reinterpret_cast<const char*>(&v), sizeof(T));
  }
  void vec(const Vec3& v) { o_.write(reinterpret_cast<const char*>(v.data()), 3 * sizeof(double)); }
  void str(const std::string& s) {
    pod<std::uint64_t>(s.size());
    o_.write(s.data(), static_cast<std::streamsize>(s.size()));
  }

 private:
  std::ostream& o_;
};

class In {
 public:
  In(const std::string& bytes, std::string path) : b_(bytes), path_(std::move(path)) {}
  template <class T>
  T pod() {
    T v;
    need(sizeof(T));
    std::memcpy(&v, b_.data() + p_, sizeof(T));
    p_ += sizeof(T);
    return v;
  }
  Vec3 vec() {
    Vec3 v;
    for (int i = 0; i < 3; ++i) v(i) = pod<double>();
    return v;
  }
  std::string str() {
    const auto n = pod<std::uint64_t>();
    need(n);
    std::string s = b_.substr(p_, n);
    p_ += n;
    return s;
  }
  // A count of elements of at least `bytes_each` bytes each: checked against the bytes left before the
  // caller allocates for it, so a damaged count cannot reserve gigabytes.
  std::uint64_t count(std::uint64_t max, std::uint64_t bytes_each = 1) {
    const auto n = pod<std::uint64_t>();
    if (n > max || n > (b_.size() - p_) / bytes_each) bad("implausible count " + std::to_string(n));
    return n;
  }
  [[noreturn]] void bad(const std::string& what) const {
    throw InputError(path_ + ": not a valid checkpoint (" + what + " at byte " + std::to_string(p_) + ")");
  }
  bool done() const { return p_ == b_.size(); }
  std::uint64_t position() const { return p_; }

 private:
  void need(std::uint64_t n) const {
    if (n > b_.size() - p_) bad("truncated");
  }
  const std::string& b_;
  std::string path_;
  std::uint64_t p_ = 0;
};

}  // namespace

void write_checkpoint(const World& w, const std::string& path, const std::string& fingerprint) {
  std::ostringstream os;
  {
    Out o(os);
    os.write(kMagic, sizeof(kMagic) - 1);
    o.pod<std::uint32_t>(kCheckpointVersion);
    o.str(fingerprint);
    o.pod(w.time_s);
    o.pod(w.step);
    o.pod(w.dt_s);
    o.pod(w.dt_floor_s);
    o.pod(w.next_id);
    o.pod<std::uint8_t>(w.time_step_check_pending);
    const auto& e = w.energy;
    for (double x : {e.kinetic_J, e.potential_J, e.normal_elastic_J, e.shear_elastic_J, e.damping_J, e.friction_J,
                     e.driven_work_J, e.removed_J, e.initial_total_J, e.potential_max_J, e.plastic_J, e.rolling_elastic_J, e.placed_J,
                     e.inertia_scaling_J})
      o.pod(x);
    // Materials, then explicit pair laws.
    o.pod<std::uint64_t>(w.materials.size());
    for (int i = 0; i < w.materials.size(); ++i) {
      const Material& m = w.materials[i];
      o.str(m.name);
      for (double x : {m.density_kg_m3, m.kv_N_m3, m.ks_N_m, m.friction_deg}) o.pod(x);
      o.pod<std::uint8_t>(m.crushable);
    }
    // The contact model: its mechanisms by name, with every parameter.
    o.str(w.contact_model.normal_name);
    o.str(w.contact_model.rolling_name);
    o.pod<std::uint64_t>(w.contact_model.params.size());
    for (const auto& [k, v] : w.contact_model.params) {
      o.str(k);
      o.pod(v);
    }
    std::vector<std::pair<int, int>> pairs;
    for (int a = 0; a < w.materials.size(); ++a)
      for (int b = a; b < w.materials.size(); ++b)
        if (w.materials.explicit_pair(a, b)) pairs.push_back({a, b});
    o.pod<std::uint64_t>(pairs.size());
    for (auto [a, b] : pairs) {
      const PairLaw& l = w.materials.pair(a, b);
      o.pod<std::int32_t>(a);
      o.pod<std::int32_t>(b);
      for (double x : {l.kv_N_m3, l.ks_N_m, l.friction_deg}) o.pod(x);
    }
    // Shapes, shared ones once.
    std::map<const Shape*, std::uint64_t> index;
    std::vector<const Shape*> shapes;
    for (const Body& b : w.bodies)
      if (index.emplace(b.shape.get(), shapes.size()).second) shapes.push_back(b.shape.get());
    o.pod<std::uint64_t>(shapes.size());
    for (const Shape* s : shapes) {
      const auto& p = s->local;
      o.pod<std::uint64_t>(p.vertices().size());
      for (const Vec3& v : p.vertices()) o.vec(v);
      o.pod<std::uint64_t>(p.face_start().size());
      for (int x : p.face_start()) o.pod<std::int32_t>(x);
      o.pod<std::uint64_t>(p.face_indices().size());
      for (int x : p.face_indices()) o.pod<std::int32_t>(x);
      for (const Plane& pl : p.planes()) {  // kept exactly: refitting them would change the last bits
        o.vec(pl.n);
        o.pod(pl.d);
      }
    }
    o.pod<std::uint64_t>(w.bodies.size());
    for (const Body& b : w.bodies) {
      o.pod(b.id);
      o.pod<std::uint64_t>(index.at(b.shape.get()));
      o.pod<std::int32_t>(b.material);
      o.pod<std::uint8_t>(static_cast<std::uint8_t>(b.kind));
      o.pod(b.mass_kg);
      o.vec(b.inertia_kg_m2);
      o.pod(b.inertia_scale);
      o.vec(b.x);
      for (double x : {b.q.w(), b.q.x(), b.q.y(), b.q.z()}) o.pod(x);
      o.vec(b.v);
      o.vec(b.L);
      o.vec(b.w);
      o.pod<std::uint8_t>(b.facet);
      o.vec(b.facet_normal_local);
      o.pod(b.parent);
      o.pod<std::int32_t>(b.generation);
    }
    std::uint64_t live = 0;
    for (const Contact& c : w.contacts) live += c.state.normal.squaredNorm() > 0.0 || c.state.separating_plane >= 0;
    o.pod(live);
    for (const Contact& c : w.contacts) {
      if (!(c.state.normal.squaredNorm() > 0.0 || c.state.separating_plane >= 0)) continue;
      o.pod(c.id_a);
      o.pod(c.id_b);
      o.vec(c.state.shear_N);
      o.vec(c.state.normal);
      o.pod(c.state.normal_force_N);
      o.pod(c.state.normal_energy_J);
      o.pod<std::int32_t>(c.state.separating_plane);
      for (double x : c.state.law_state) o.pod(x);
    }
  }
  std::string bytes = os.str();
  const std::uint64_t sum = fnv1a(std::string_view(bytes.data(), bytes.size()));
  bytes.append(reinterpret_cast<const char*>(&sum), sizeof sum);
  io::write_file_atomically(path, [&](std::ostream& out) { out.write(bytes.data(), static_cast<std::streamsize>(bytes.size())); });
}

World read_checkpoint(const std::string& path, const std::string& fingerprint) {
  std::string bytes = io::read_file(path);
  if (bytes.compare(0, sizeof(kMagic) - 1, kMagic) != 0)
    throw InputError(path + ": not a ballast checkpoint (no BALLAST-CHECKPOINT header)");
  {
    In head(bytes, path);
    for (size_t i = 0; i < sizeof(kMagic) - 1; ++i) head.pod<char>();
    const auto version = head.pod<std::uint32_t>();
    if (version != kCheckpointVersion)
      throw InputError(path + ": checkpoint version " + std::to_string(version) + ", this build reads version " +
                       std::to_string(kCheckpointVersion));
  }
  if (bytes.size() < sizeof(kMagic) - 1 + 4 + 8) throw InputError(path + ": not a valid checkpoint (truncated)");
  std::uint64_t stored;
  std::memcpy(&stored, bytes.data() + bytes.size() - sizeof stored, sizeof stored);
  bytes.resize(bytes.size() - sizeof stored);
  if (fnv1a(std::string_view(bytes.data(), bytes.size())) != stored)
    throw InputError(path + ": the checkpoint is damaged (its checksum does not match its contents)");
  In in(bytes, path);
  for (size_t i = 0; i < sizeof(kMagic) - 1; ++i) in.pod<char>();
  in.pod<std::uint32_t>();
  const std::string written_for = in.str();
  if (!fingerprint.empty() && written_for != fingerprint)
    throw InputError(path + ": the checkpoint belongs to another scene (fingerprint " + written_for + ", this scene's is " +
                     fingerprint + ")");
  World w;
  w.time_s = in.pod<double>();
  w.step = in.pod<std::int64_t>();
  w.dt_s = in.pod<double>();
  w.dt_floor_s = in.pod<double>();
  w.next_id = in.pod<std::int64_t>();
  w.time_step_check_pending = in.pod<std::uint8_t>() != 0;
  auto& e = w.energy;
  for (double* x : {&e.kinetic_J, &e.potential_J, &e.normal_elastic_J, &e.shear_elastic_J, &e.damping_J, &e.friction_J,
                    &e.driven_work_J, &e.removed_J, &e.initial_total_J, &e.potential_max_J, &e.plastic_J,
                    &e.rolling_elastic_J, &e.placed_J, &e.inertia_scaling_J})
    *x = in.pod<double>();
  const auto nm = in.count(1 << 16);
  for (std::uint64_t i = 0; i < nm; ++i) {
    Material m;
    m.name = in.str();
    m.density_kg_m3 = in.pod<double>();
    m.kv_N_m3 = in.pod<double>();
    m.ks_N_m = in.pod<double>();
    m.friction_deg = in.pod<double>();
    m.crushable = in.pod<std::uint8_t>() != 0;
    w.materials.add(m, path + ": material");
  }
  {
    const std::string normal = in.str(), rolling = in.str();
    ParamValues params;
    const auto n = in.count(1 << 10);
    for (std::uint64_t i = 0; i < n; ++i) {
      const std::string k = in.str();
      params[k] = in.pod<double>();
    }
    try {
      w.contact_model = make_contact_model(normal, rolling, params);
    } catch (const std::exception& err) {
      in.bad(std::string("contact model: ") + err.what());
    }
  }
  const auto np = in.count(1 << 20);
  for (std::uint64_t i = 0; i < np; ++i) {
    const int a = in.pod<std::int32_t>(), b = in.pod<std::int32_t>();
    const double kv = in.pod<double>(), ks = in.pod<double>(), phi = in.pod<double>();
    w.materials.set_pair(a, b, kv, ks, phi, path + ": pair");
  }
  const auto ns = in.count(1ull << 32);
  std::vector<std::shared_ptr<const Shape>> shapes;
  for (std::uint64_t i = 0; i < ns; ++i) {
    std::vector<Vec3> v(in.count(1 << 24, sizeof(Vec3)));
    for (auto& x : v) x = in.vec();
    std::vector<int> start(in.count(1 << 24, 4));
    for (auto& x : start) x = in.pod<std::int32_t>();
    std::vector<int> idx(in.count(1 << 26, 4));
    for (auto& x : idx) x = in.pod<std::int32_t>();
    std::vector<std::vector<int>> faces;
    for (size_t f = 0; f + 1 < start.size(); ++f) {
      if (start[f] < 0 || start[f + 1] < start[f] || start[f + 1] > static_cast<int>(idx.size())) in.bad("face table");
      faces.emplace_back(idx.begin() + start[f], idx.begin() + start[f + 1]);
    }
    std::vector<Plane> planes(faces.size());
    for (auto& pl : planes) {
      pl.n = in.vec();
      pl.d = in.pod<double>();
    }
    try {
      shapes.push_back(Shape::make(ConvexPolyhedron::restore(std::move(v), faces, std::move(planes))));
    } catch (const std::exception& err) {
      in.bad(std::string("shape ") + std::to_string(i) + ": " + err.what());
    }
  }
  const auto nb = in.count(1ull << 32);
  for (std::uint64_t i = 0; i < nb; ++i) {
    Body b;
    b.id = in.pod<std::int64_t>();
    const auto s = in.pod<std::uint64_t>();
    if (s >= shapes.size()) in.bad("shape index");
    b.shape = shapes[s];
    b.material = in.pod<std::int32_t>();
    if (b.material < 0 || b.material >= w.materials.size()) in.bad("material index");
    const auto kind = in.pod<std::uint8_t>();
    if (kind > 2) in.bad("body kind");
    b.kind = static_cast<BodyKind>(kind);
    b.mass_kg = in.pod<double>();
    b.inertia_kg_m2 = in.vec();
    b.inertia_scale = in.pod<double>();
    if (!(b.inertia_scale >= 1.0 && std::isfinite(b.inertia_scale))) in.bad("inertia scale");
    b.x = in.vec();
    const double qw = in.pod<double>(), qx = in.pod<double>(), qy = in.pod<double>(), qz = in.pod<double>();
    b.q = Quat(qw, qx, qy, qz);
    b.v = in.vec();
    b.L = in.vec();
    b.w = in.vec();
    b.facet = in.pod<std::uint8_t>() != 0;
    b.facet_normal_local = in.vec();
    b.parent = in.pod<std::int64_t>();
    b.generation = in.pod<std::int32_t>();
    Placement p;
    p.update(b);
    w.bodies.push_back(std::move(b));
    w.placements.push_back(std::move(p));
  }
  const auto nc = in.count(1ull << 36);
  for (std::uint64_t i = 0; i < nc; ++i) {
    Contact c;
    c.id_a = in.pod<std::int64_t>();
    c.id_b = in.pod<std::int64_t>();
    c.state.shear_N = in.vec();
    c.state.normal = in.vec();
    c.state.normal_force_N = in.pod<double>();
    c.state.normal_energy_J = in.pod<double>();
    c.state.separating_plane = in.pod<std::int32_t>();
    for (double& x : c.state.law_state) x = in.pod<double>();
    w.contacts.push_back(c);  // indices resolved by the broad phase's first rebuild
  }
  if (!in.done()) in.bad("trailing bytes");
  ++w.topology_version;
  return w;
}

}  // namespace ballast::sim
