#include "ballast/sim/world.h"

#include <algorithm>
#include <cmath>

namespace ballast::sim {

double EnergyLedger::residual() const {
  const double scale = std::max({std::abs(kinetic_J), std::abs(potential_J - 0.0), std::abs(normal_elastic_J),
                                 std::abs(damping_J), std::abs(friction_J), std::abs(plastic_J), std::abs(driven_work_J),
                                 std::abs(initial_total_J), 1e-300});
  return (total() - initial_total_J) / scale;
}

void World::scale_inertia(int i, double factor) {
  Body& b = bodies[i];
  const double kinetic = 0.5 * b.inertial_mass_kg() * b.v.squaredNorm() + 0.5 * b.L.dot(b.w);
  b.inertia_scale *= factor;
  b.v /= factor;
  b.w /= factor;  // L = I w with I scaled: the same L
  energy.inertia_scaling_J += kinetic * (1.0 - 1.0 / factor);
}

void World::raise_critical_step(int i, double critical_s, double target_s) {
  const double ratio = target_s / critical_s;
  scale_inertia(i, ratio * ratio * (1.0 + 1e-12));
}

int World::add(Body b) {
  b.id = next_id++;
  Placement p;
  p.update(b);
  bodies.push_back(std::move(b));
  placements.push_back(std::move(p));
  ++topology_version;
  return static_cast<int>(bodies.size()) - 1;
}

void World::replace(int i, Body b) {
  b.id = next_id++;
  placements[i].update(b);
  bodies[i] = std::move(b);
  ++topology_version;
}

int World::remove_if(const std::function<bool(const Body&)>& drop) {
  size_t w = 0;
  for (size_t r = 0; r < bodies.size(); ++r) {
    if (drop(bodies[r])) continue;
    if (w != r) {
      bodies[w] = std::move(bodies[r]);
      placements[w] = std::move(placements[r]);
    }
    ++w;
  }
  const int removed = static_cast<int>(bodies.size() - w);
  bodies.resize(w);
  placements.resize(w);
  // Contact indices are stale now; the broad phase rebuilds and carries states over by body id.
  if (removed) ++topology_version;
  return removed;
}

int World::dynamic_count() const {
  return static_cast<int>(std::count_if(bodies.begin(), bodies.end(), [](const Body& b) { return b.dynamic(); }));
}

double World::dynamic_mass_kg() const {
  double m = 0.0;
  for (const auto& b : bodies)
    if (b.dynamic()) m += b.mass_kg;
  return m;
}

double World::min_dynamic_r_eq() const {
  double r = 0.0;
  for (const auto& b : bodies)
    if (b.dynamic()) r = r == 0.0 ? b.shape->local.r_eq() : std::min(r, b.shape->local.r_eq());
  return r;
}

}  // namespace ballast::sim
