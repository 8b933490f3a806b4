// The pressed pack: a crowded box of rocks pressed by a driven plate, crushing on with weak rocks,
// shared by the restart test (tests/sim/io) and the broad phase's margin test (tests/sim/contact).
#pragma once
#include <cstdint>
#include <memory>
#include <vector>

#include "ballast/sim/crushing.h"
#include "ballast/sim/mechanisms/catalogue.h"
#include "sim_fixtures.h"

namespace ballast::sim::test {

// 80 rocks in a box (crowded_pack) pressed by a plate driven down at 3 m/s, crushing on with a weak
// strength: from about step 400 rocks break under the plate, and the time-step checks after the
// breaks (their fragments' contacts are stiffer) reduce the step.
struct PressedPack {
  World world;
  int plate = -1;
};

inline PressedPack pressed_pack() {
  PressedPack p;
  p.world = crowded_pack(5, 4, 4, 0.009, 7);
  World& w = p.world;
  double top = -1.0;
  for (std::size_t i = 0; i < w.bodies.size(); ++i)
    if (w.bodies[i].dynamic()) top = std::max(top, w.placements[i].bounds.hi.z());
  // 1 mm inside the side walls (crowded_pack: 8 mm beyond the outer centres), just touching the top.
  const double hx = 0.5 * (4 * 0.009 + 0.016) - 0.001, hy = 0.5 * (3 * 0.009 + 0.016) - 0.001;
  const ConvexPolyhedron plate =
      ConvexPolyhedron::from_halfspaces(std::vector<Plane>{{Vec3::UnitX(), hx},
                                                           {-Vec3::UnitX(), hx},
                                                           {Vec3::UnitY(), hy},
                                                           {-Vec3::UnitY(), hy},
                                                           {Vec3::UnitZ(), top + 0.01},
                                                           {-Vec3::UnitZ(), -(top - 0.0002)}});
  p.plate = w.add(make_body(plate, 1, BodyKind::driven, 0.0));
  w.bodies[p.plate].v = Vec3(0.0, 0.0, -3.0);
  return p;
}

// The settling pack's engine (damping 0.7, dt 2.5e-5 s).
inline EngineSettings pressing() { return settling(); }

// The crushing stage keeps its break events outside the World: a restarted run makes its own.
inline std::unique_ptr<Stage> weak_crushing(std::vector<BreakEvent>* events) {
  MechanismSettings m;
  m.set("f0_Pa_m", 5e3);  // a fifteenth of the seed's: the rocks break under the plate
  return make_crushing(make_crush_settings(m), events);
}

inline std::vector<std::int64_t> break_record(const std::vector<BreakEvent>& events, std::int64_t after_step) {
  std::vector<std::int64_t> r;
  for (const BreakEvent& e : events)
    if (e.step >= after_step) {
      r.insert(r.end(), {e.step, e.parent});
      r.insert(r.end(), e.fragments.begin(), e.fragments.end());
    }
  return r;
}

}  // namespace ballast::sim::test
