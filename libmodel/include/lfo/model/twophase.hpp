// Two-phase inputs of the models from a run's series and centred profile (physics.md §6.6),
// in number units: ρ in particles per d³, m_s and m_g in particles per d² of base area η = l_x l_y.
#pragma once

#include <vector>

namespace lfo::model {

/// A binned profile with its binning metadata (e.g. the centred profile ρ*(ζ)).
struct BinnedProfile {
  std::vector<double> centre;  ///< bin centres [d]
  std::vector<double> value;   ///< e.g. number density [d⁻³]
  double bin = 0.0;            ///< bin width [d]
};

struct TwoPhaseInput {
  std::vector<double> z_cm;             ///< z_cm(t) per sample [d], lab frame
  std::vector<double> wall_z;           ///< z_w(t) per sample [d] (may be empty)
  std::vector<double> n_below;          ///< particles below z_cm per sample
  std::vector<std::vector<double>> n_solid;  ///< per g_free: particles in (z_cm, z_top] per sample
  std::vector<double> g_free;           ///< the criteria [d]
  double base_area = 25.0;              ///< η = l_x l_y [d²]
  double particles = 300.0;             ///< N
  BinnedProfile centred;                ///< ρ*(ζ) for the profile-based m_s' (optional)
};

struct TwoPhase {
  double h_g = 0.0;        ///< ⟨z_cm⟩ [d] (the paper's choice)
  double h_g_floor = 0.0;  ///< ⟨z_cm − z_w − a⟩ [d] (variant)
  double rho_g = 0.0;      ///< ⟨N_below⟩/(η h_g) [d⁻³]
  double m_g = 0.0;        ///< ⟨N_below⟩/η [d⁻²]
  std::vector<double> m_s; ///< ⟨N_solid⟩/η per g_free [d⁻²]; m_s[0] is the primary
  double m_s_profile = 0.0;  ///< ∫_0^{ζ_s} ρ* dζ, ζ_s where ρ* stays below 0.1 max ρ* [d⁻²] (0: no profile)
  double F = 0.0;          ///< N/η [d⁻²]
};

/// Computes the inputs; throws InputError for empty, mismatched or non-finite series and for
/// non-positive results (h_g ≤ 0, no particle below z_cm).
TwoPhase two_phase(const TwoPhaseInput& in);

}  // namespace lfo::model
