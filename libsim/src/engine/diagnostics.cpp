// Diagnostics of the engine's state (Simulation's members): energy, overlaps, and the invariants
// checked before every event with engine.check_invariants.
#include "lfo/sim/simulation.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include "engine/engine_detail.hpp"
#include "lfo/sim/kinematics.hpp"
#include "lfo/sim/lattice.hpp"
#include "lfo/sim/predict.hpp"

namespace lfo::sim {
using namespace engine_detail;

double Simulation::total_energy() const {
  double e = 0.0;
  for (std::size_t i = 0; i < size(); ++i) {
    const Vec3 v = vel_at(static_cast<std::uint32_t>(i));
    e += 0.5 * norm2(v) + 0.5 * inertia_ * norm2(w_[i]) + (grid_.pz ? 0.0 : g_ * pos_at(static_cast<std::uint32_t>(i)).z);
  }
  return e;
}

double Simulation::max_overlap_now() const {
  double worst = 0.0;
  const WallState w = wall();
  std::vector<Vec3> r(size());
  for (std::size_t i = 0; i < size(); ++i) {
    const Vec3 ri = r[i] = pos_at(static_cast<std::uint32_t>(i));
    if (has_floor_) worst = std::max(worst, w.z + kRadius - ri.z);
    if (!grid_.px) worst = std::max({worst, kRadius - ri.x, ri.x - (grid_.Lx - kRadius)});
    if (!grid_.py) worst = std::max({worst, kRadius - ri.y, ri.y - (grid_.Ly - kRadius)});
  }
  return std::max(worst, deepest_overlap(r, params_).depth);
}

void Simulation::check_particle(std::uint32_t i) const {
  // Invariants (engine issue): no overlap beyond 1e-9 d with a neighbour or a wall, no particle
  // outside the box. Checked before the event is applied, at the event time.
  constexpr double kTol = 1e-9;
  const Vec3 ri = pos_at(i);
  auto fail = [&](const std::string& what) {
    throw std::logic_error("invariant violated at t = " + std::to_string(now_) + ", particle " + std::to_string(i) + ": " + what);
  };
  if (has_floor_) {
    const double gap = ri.z - kRadius - wall().z;
    if (gap < -kTol) fail("below the floor by " + std::to_string(-gap));
  }
  if (!grid_.px && (ri.x < kRadius - kTol || ri.x > grid_.Lx - kRadius + kTol)) fail("outside the side walls in x");
  if (!grid_.py && (ri.y < kRadius - kTol || ri.y > grid_.Ly - kRadius + kTol)) fail("outside the side walls in y");
  auto check = [&](std::int32_t j) {
    if (static_cast<std::uint32_t>(j) == i) return;
    const Vec3 rj = pos_at(static_cast<std::uint32_t>(j));
    const Vec3 d = separation(ri, rj);
    if (1.0 - norm(d) > kTol) fail("overlaps particle " + std::to_string(j) + " by " + std::to_string(1.0 - norm(d)));
  };
  if (lists_) {
    for (std::uint32_t k = 0; k < k_[i].list_count; ++k)
      check(static_cast<std::int32_t>(list_[static_cast<std::size_t>(i) * cap_ + k] & kIndexMask));
  } else {
    grid_.for_each_neighbour(grid_.cx[i], grid_.cy[i], grid_.cz[i], [&](std::uint32_t cell, double, double, double, int) {
      for (std::int32_t j = grid_.head[cell]; j >= 0; j = grid_.next[j]) check(j);
    });
  }
}

}  // namespace lfo::sim
