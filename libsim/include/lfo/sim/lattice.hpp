// Initial state: the "strongly perturbed, low-density crystalline state" of the paper,
// made concrete in physics.md §1.3 [PROPOSAL]: a simple-cubic lattice of spacing `init.spacing`
// inside the allowed centre range, every site at least `perturbation` from a wall, each site
// displaced uniformly in [−p, p]³, Gaussian velocities of variance `temperature` per component,
// spins of variance `rotational_temperature`/I per component (I = q m a²).
// Open box: layers from z0 (default A + 1) upwards, filled lowest first.
// Periodic box: N sites spread evenly over the whole lattice; total momentum removed and the
// kinetic temperature rescaled to exactly `temperature`.
#pragma once

#include <cstddef>
#include <cstdint>
#include <limits>
#include <vector>

#include "lfo/sim/params.hpp"
#include "lfo/sim/vec3.hpp"

namespace lfo::sim {

struct LatticeShape {
  std::int64_t nx = 0, ny = 0;  ///< sites across x and y
  std::int64_t nz_max = 0;      ///< layers that fit (periodic z), else unbounded (INT64_MAX)
  double x0 = 0, dx = 0, y0 = 0, dy = 0, z0 = 0, dz = 0;  ///< first site and spacing per axis
};

LatticeShape lattice_shape(const Params& p);

struct ParticleStates {
  std::vector<Vec3> r, v, w;  ///< positions [d], velocities [d/t_g], angular velocities [1/t_g]
};

/// The initial particle states for `p` (resolved), reproducible from init.seed.
ParticleStates initial_state(const Params& p);

/// The deepest overlap 1 − |r_i − r_j| [d] between two spheres at positions `r` in p's box
/// (periodic sides by the minimum image), and the pair; depth ≤ 0 when no two touch. Spheres are
/// binned in cells of at least 1 d, so the cost is O(N). Returns at the first pair deeper than
/// `stop_above`.
struct PairOverlap {
  double depth = 0.0;
  std::size_t i = 0, j = 0;
};
PairOverlap deepest_overlap(const std::vector<Vec3>& r, const Params& p,
                            double stop_above = std::numeric_limits<double>::infinity());

}  // namespace lfo::sim
