// Loading a filled Hummel pack to each peak force (hummel.h).
#include <sstream>

#include "ballast/sim/sim_error.h"
#include "hummel_device.h"

namespace ballast::sim {

using namespace hummel_detail;

World hummel_world(const io::ShapeSet& pack, const HummelSettings& s, std::int64_t* plate_id) {
  World w;
  const Device dev = add_device(w, s);
  if (s.rock_steel_kv_N_m3 || s.rock_steel_ks_N_m || s.rock_steel_friction_deg) {
    const PairLaw series = w.materials.pair(dev.rock, dev.steel);
    w.materials.set_pair(dev.rock, dev.steel, s.rock_steel_kv_N_m3.value_or(series.kv_N_m3),
                         s.rock_steel_ks_N_m.value_or(series.ks_N_m), s.rock_steel_friction_deg.value_or(series.friction_deg),
                         "rock_steel");
  }
  w.contact_model = make_contact_model(s.mechanisms);
  for (const auto& e : pack.shapes) w.add(make_body(e.shape, dev.rock, BodyKind::dynamic, s.rock.density_kg_m3));
  double top = -1e300;
  for (size_t i = 0; i < w.bodies.size(); ++i)
    if (w.bodies[i].dynamic()) top = std::max(top, w.placements[i].bounds.hi.z());
  const int plate = w.add(make_body(plate_polyhedron(s, top + 0.001), dev.steel, BodyKind::driven, 0.0));
  if (plate_id) *plate_id = w.bodies[plate].id;
  return w;
}

HummelResult run_hummel(const io::ShapeSet& pack, const HummelSettings& s, const Observers& observers) {
  validate(s);
  if (pack.shapes.empty()) throw InputError("loading: the pack is empty");
  HummelResult result;
  for (double peak : s.peak_forces_N) {
    std::int64_t plate = -1;
    Simulation sim(hummel_world(pack, s, &plate), hummel_engine(s, s.load_damping));
    std::vector<BreakEvent> events;
    if (s.mechanisms.crushing) sim.insert_before("integrate", make_crushing(make_crush_settings(s.mechanisms), &events));
    std::ostringstream label;
    label << "load to " << peak / 1000.0 << " kN";
    for (RunObserver* ob : observers) ob->stage(sim, label.str());
    HummelPeakResult r;
    r.peak_target_N = peak;
    r.psd_before = sieve_analysis(sim.world());
    ControlProgram program = ControlProgram::to_peak(peak, s.plate_speed_m_s, s.hold_s, s.cycles, s.cycle_low_fraction);
    program.frame_stiffness_N_m = s.frame_stiffness_N_m;
    PlateController controller(program);
    LoadTestOptions o;
    o.record_every = s.record_every;
    o.min_plate_z_m = 0.5 * s.plate_thickness_m + 0.1 * s.sample_height_m;  // the plate's centre may not go lower
    std::ostringstream target;
    target.precision(4);
    target << "peak force " << peak / 1000.0 << " kN";
    r.test = run_load_test(sim, plate, controller, &events, o, observers, target.str());
    r.psd_after = sieve_analysis(sim.world());
    r.rocks_before = r.psd_before.rocks;
    r.rocks_after = r.psd_after.rocks;
    r.mass_before_kg = r.psd_before.mass_kg;
    r.mass_after_kg = r.psd_after.mass_kg;
    result.peaks.push_back(std::move(r));
  }
  return result;
}

}  // namespace ballast::sim
