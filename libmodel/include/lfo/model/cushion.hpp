// The dilute cushion under the dense cluster (physics.md §7.5) [PROPOSAL, found in exploratory
// runs: not the paper's model]. The thermodynamic model's spring is a gas column of height h;
// the paper takes h = ⟨z_cm⟩ (§7.2). The cushion variant takes the height of the dilute layer
// between the mean floor and the lower edge of the cluster, read off the centred profile ρ*(ζ),
// first averaged over a window of `smoothing` d (1 d: one particle layer) [PROPOSAL beyond
// §7.5: 0.25 d bins resolve the cluster's layers, ρ* swings 0.3 ↔ 2 d⁻³ between them at
// S ≤ 256, and a walk down from ζ = 0 would stop in the first gap between two layers]:
//   ρ_plateau  = mean of ρ* over the bins where ρ* ≥ 0.8 max ρ*,
//   ζ_edge(f)  = walking down from ζ = 0, where ρ* first falls below f ρ_plateau (linear
//                interpolation between the two bins that bracket the crossing),
//   h_cushion  = ⟨z_cm⟩ + ζ_edge  (ζ_edge < 0; lab frame, mean floor at 0, as h_g),
// and ω₀² = γ g / h_cushion (omega0_cushion, models.hpp).
// Units: ζ and heights in d, ρ* in particles per d³.
#pragma once

#include "lfo/model/twophase.hpp"

namespace lfo::model {

struct Cushion {
  double rho_plateau = 0;  ///< [d⁻³]
  double zeta_edge = 0;    ///< the cluster's lower edge relative to z_cm [d] (< 0)
  double h_cushion = 0;    ///< ⟨z_cm⟩ + ζ_edge [d]
  double fraction = 0.5;   ///< f
  double smoothing = 1.0;  ///< the averaging window [d]
};

/// The cushion of a centred profile at fraction f ∈ (0, 1), given ⟨z_cm⟩ [d], after a box
/// average of width `smoothing` d (0: none). Throws InputError naming the reason when the
/// profile is empty or malformed, holds no dense cluster at or below ζ = 0, never falls below
/// f ρ_plateau beneath it, or gives h_cushion ≤ 0.
Cushion cushion_height(const BinnedProfile& centred, double mean_z_cm, double fraction = 0.5, double smoothing = 1.0);

/// A binned profile averaged over a box window of `width` d: each bin's value is the mean of the
/// profile over [centre − width/2, centre + width/2] (the bins it overlaps weighted by the
/// overlap; beyond the ends the profile counts as 0). width ≤ bin: the profile unchanged.
BinnedProfile box_average(const BinnedProfile& p, double width);

}  // namespace lfo::model
