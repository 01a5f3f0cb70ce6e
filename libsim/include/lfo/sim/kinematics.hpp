// Free flight under gravity between events (physics.md §3):
//   r(t) = r_i + v_i τ − (g/2) τ² ẑ,  v(t) = v_i − g τ ẑ,  τ = t − t_i;  w constant.
#pragma once

#include "lfo/sim/vec3.hpp"

namespace lfo::sim {

/// Position after a free flight of duration tau under gravity g (along −z).
inline Vec3 flight_position(const Vec3& r, const Vec3& v, double tau, double g) {
  return {r.x + v.x * tau, r.y + v.y * tau, r.z + tau * (v.z - 0.5 * g * tau)};
}

/// Velocity after a free flight of duration tau.
inline Vec3 flight_velocity(const Vec3& v, double tau, double g) { return {v.x, v.y, v.z - g * tau}; }

}  // namespace lfo::sim
