// Sphere–slab geometry of the observers (physics.md §6.5): one home for the exact volumes.
#pragma once

#include <algorithm>
#include <numbers>

#include "lfo/sim/params.hpp"

namespace lfo::sim::observe {

/// F(u) = π (a² u − u³/3), u clamped to [−a, a]: the volume of a sphere of radius a between its
/// centre's height and u above it (negative below) [d³]. A slab [z1, z2)'s share is F(z2 − zc) − F(z1 − zc)
/// (= π ∫ (a² − (z − zc)²) dz over the overlap);
/// summed over adjacent slabs it telescopes to the whole sphere, F(a) − F(−a) = 4πa³/3, and it
/// needs no division (a profile's volumes are most of an observed column's sampling cost).
inline double sphere_volume_below(double u) {
  u = std::clamp(u, -kRadius, kRadius);
  return std::numbers::pi * u * (kRadius * kRadius - u * u * (1.0 / 3.0));
}

}  // namespace lfo::sim::observe
