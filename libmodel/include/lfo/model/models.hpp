// The two predictions of the LFO frequency ω₀ and the paper's forced oscillator
// (physics.md §7; Rivas, Luding & Thornton 2013, Sec. 3–4).
//
// Units: number units of physics.md §6.6 — ρ_g in particles per d³, m_s and m_g in particles
// per d² of base area, h_g in d, g in d/t_g²; ω₀ in rad/t_g.
#pragma once

#include <stdexcept>

#include "lfo/base/error.hpp"
#include <string>

namespace lfo::model {

/// Bad model input (non-positive or non-finite densities, heights, ...): the message names the
/// quantity and its allowed range.
class InputError : public lfo::Error {
 public:
  explicit InputError(const std::string& what) : lfo::Error(lfo::ErrorKind::input, what) {}
};

/// Continuum model [PAPER, physics.md §7.1]: ω₀² = g ρ_g / m_s.
double omega0_continuum(double rho_g, double m_s, double g = 1.0);

/// Thermodynamic model [PAPER, physics.md §7.2]: ω₀² = γ g / h_g, with γ = 1.67 in the paper.
double omega0_thermodynamic(double h_g, double gamma = 1.67, double g = 1.0);

/// Cushion variant of the thermodynamic model [PROPOSAL, physics.md §7.5; not the paper's]:
/// ω₀² = γ g / h_cushion, h_cushion the dilute layer's height under the cluster (cushion.hpp).
double omega0_cushion(double h_cushion, double gamma = 1.67, double g = 1.0);

/// The paper's forced oscillator ξ'' + ω₀² ξ = F₀ cos(2ωt) + C (physics.md §7.1) [PAPER]:
/// ω₀² = g ρ_g/m_s, F₀ = (3/2) g ρ_g S/m_s, C = (1/2) ρ_g S/m_s + g (m_g/m_s − 1),
/// with the drive b(t) = A sin(ωt) and S = A²ω².
struct ForcedOscillator {
  double omega0 = 0.0;  ///< natural frequency [rad/t_g]
  double F0 = 0.0;      ///< forcing amplitude [d/t_g²]
  double omega = 0.0;   ///< drive frequency ω [rad/t_g]; the forcing is at 2ω
  double C = 0.0;       ///< constant forcing [d/t_g²]

  /// Coefficients from the two-phase inputs and the drive (physics.md §7.1).
  static ForcedOscillator from_inputs(double rho_g, double m_s, double m_g, double S, double omega, double g = 1.0);

  /// Right-hand side of the first-order form y1' = y2, y2' = −ω₀² y1 + F₀ cos(2ωt) + C.
  void rhs(double t, const double y[2], double dydt[2]) const;

  /// Exact solution from ξ(0) = ξ0, ξ'(0) = 0 (validation.md T15), for ω₀ ≠ 2ω.
  double exact(double t, double xi0) const;
};

}  // namespace lfo::model
