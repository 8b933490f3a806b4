// Loading a filled Hummel pack to each peak force (hummel.h).
#include <algorithm>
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

namespace {

ControlProgram program_for(const HummelSettings& s, double peak) {
  ControlProgram program = ControlProgram::to_peak(peak, s.plate_speed_m_s, s.hold_s, s.cycles, s.cycle_low_fraction, s.unload_speed_m_s);
  program.frame_stiffness_N_m = s.frame_stiffness_N_m;
  program.lab_speed_m_s = s.lab_speed();
  return program;
}

LoadTestOptions options_for(const HummelSettings& s) {
  LoadTestOptions o;
  o.record_every = s.record_every;
  o.min_plate_z_m = 0.5 * s.plate_thickness_m + 0.1 * s.sample_height_m;  // the plate's centre may not go lower
  return o;
}

std::string kn(const char* what, double peak) {
  std::ostringstream o;
  o.precision(4);
  o << what << peak / 1000.0 << " kN";
  return o.str();
}

}  // namespace

HummelResult run_hummel_shared(const io::ShapeSet& pack, const HummelSettings& s, const Observers& observers) {
  validate(s);
  if (pack.shapes.empty()) throw InputError("loading: the pack is empty");
  std::vector<size_t> order(s.peak_forces_N.size());
  for (size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) { return s.peak_forces_N[a] < s.peak_forces_N[b]; });
  const double top = s.peak_forces_N[order.back()];
  std::int64_t plate = -1;
  Simulation sim(hummel_world(pack, s, &plate), hummel_load_engine(s));
  std::vector<BreakEvent> events;
  if (s.mechanisms.crushing) sim.insert_before("integrate", make_crushing(make_crush_settings(s.mechanisms), &events));
  for (RunObserver* ob : observers) ob->stage(sim, kn("load to ", top));
  const Psd before = sieve_analysis(sim.world());
  LoadTest main(sim, plate, PlateController(program_for(s, top)), &events, options_for(s), observers, kn("peak force ", top));
  HummelResult result;
  result.peaks.resize(s.peak_forces_N.size());
  auto finish = [&](size_t index, LoadTestResult test, const World& w) {
    HummelPeakResult& r = result.peaks[index];
    r.peak_target_N = s.peak_forces_N[index];
    r.test = std::move(test);
    r.psd_before = before;
    r.psd_after = sieve_analysis(w);
    r.rocks_before = before.rocks;
    r.rocks_after = r.psd_after.rocks;
    r.mass_before_kg = before.mass_kg;
    r.mass_after_kg = r.psd_after.mass_kg;
  };
  size_t next = 0;  // the next lower peak to branch off, in order
  while (true) {
    // A lower peak is reached: the run to that peak would reverse here. Its unloading continues from
    // a copy of this state, with the same controller state and that peak's program.
    while (next + 1 < order.size() && main.controller().phase() == Phase::load && main.force_N() >= s.peak_forces_N[order[next]]) {
      const double peak = s.peak_forces_N[order[next]];
      Simulation branch_sim(World(sim.world()), hummel_load_engine(s));
      std::vector<BreakEvent> branch_events = events;
      if (s.mechanisms.crushing) branch_sim.insert_before("integrate", make_crushing(make_crush_settings(s.mechanisms), &branch_events));
      branch_sim.notices() = sim.notices();
      for (RunObserver* ob : observers) ob->stage(branch_sim, kn("unload from ", peak));
      LoadTest branch(main, branch_sim, main.controller().with_program(program_for(s, peak)), &branch_events, observers);
      while (branch.iterate()) {
      }
      finish(order[next], branch.take_result(), branch_sim.world());
      result.stopped = result.stopped || result.peaks[order[next]].test.stopped;
      ++next;
    }
    if (!main.iterate()) break;
  }
  finish(order.back(), main.take_result(), sim.world());
  result.stopped = result.stopped || result.peaks[order.back()].test.stopped;
  if (!result.stopped && next + 1 != order.size()) throw std::logic_error("run_hummel_shared: a lower peak was never reached by the loading");
  return result;
}

HummelResult run_hummel(const io::ShapeSet& pack, const HummelSettings& s, const Observers& observers) {
  validate(s);
  if (pack.shapes.empty()) throw InputError("loading: the pack is empty");
  HummelResult result;
  for (double peak : s.peak_forces_N) {
    std::int64_t plate = -1;
    Simulation sim(hummel_world(pack, s, &plate), hummel_load_engine(s));
    std::vector<BreakEvent> events;
    if (s.mechanisms.crushing) sim.insert_before("integrate", make_crushing(make_crush_settings(s.mechanisms), &events));
    std::ostringstream label;
    label << "load to " << peak / 1000.0 << " kN";
    for (RunObserver* ob : observers) ob->stage(sim, label.str());
    HummelPeakResult r;
    r.peak_target_N = peak;
    r.psd_before = sieve_analysis(sim.world());
    PlateController controller(program_for(s, peak));
    r.test = run_load_test(sim, plate, controller, &events, options_for(s), observers, kn("peak force ", peak));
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
