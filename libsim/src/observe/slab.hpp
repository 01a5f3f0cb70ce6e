// Sphere–slab geometry of the observers (physics.md §6.5): one home for the exact volumes.
#pragma once

#include <algorithm>
#include <numbers>

#include "lfo/sim/params.hpp"

namespace lfo::sim::observe {

/// Volume of a sphere of radius a centred at height zc inside the slab [z1, z2) [d³]:
/// V = π ∫ (a² − (z − zc)²) dz over the overlap.
inline double slab_volume(double zc, double z1, double z2) {
  const double lo = std::max(z1, zc - kRadius), hi = std::min(z2, zc + kRadius);
  if (hi <= lo) return 0.0;
  const double u1 = lo - zc, u2 = hi - zc;
  return std::numbers::pi * (kRadius * kRadius * (u2 - u1) - (u2 * u2 * u2 - u1 * u1 * u1) / 3.0);
}

/// F(u) = π (a² u − u³/3), u clamped to [−a, a]: the volume of a sphere of radius a between its
/// centre's height and u above it (negative below) [d³]. A slab's share is F(z2 − zc) − F(z1 − zc);
/// summed over adjacent slabs it telescopes to the whole sphere, F(a) − F(−a) = 4πa³/3, and it
/// needs no division (a profile's volumes are most of an observed column's sampling cost).
inline double sphere_volume_below(double u) {
  u = std::clamp(u, -kRadius, kRadius);
  return std::numbers::pi * u * (kRadius * kRadius - u * u * (1.0 / 3.0));
}

}  // namespace lfo::sim::observe
