// Fitted LFO frequency: a damped-oscillator fit of the spectrum and a fit of the
// autocorrelation of z_cm(t) (physics.md §6.2 [PROPOSAL]; Oyarte Gálvez, Rivas & van der Meer,
// arXiv:1710.09368: the LFO as a noise-driven damped oscillator).
//
// The picture: ξ'' + γ ξ' + ω_n² ξ = noise. Its one-sided PSD is
//   P(ω) = P_L ω_n⁴ / ((ω_n² − ω²)² + γ² ω²),
// peaked at ω_peak = √(ω_n² − γ²/2) (no peak for γ² ≥ 2ω_n²), and its autocorrelation is
//   C(t)/C(0) = e^{−t/τ} [cos ω_d t + sin(ω_d t)/(ω_d τ)],  τ = 2/γ,  ω_d = √(ω_n² − γ²/4),
// the e^{−t/τ} cos(ω_d t) form plus the term that makes C smooth at t = 0 (a differentiable
// signal). Quality factor Q = ω_n/γ = ω_n τ/2. Three frequencies therefore describe one peak:
// ω_n > ω_d > ω_peak; for the LFO's Q ≈ 2–4 they differ by 1.5–6%. lfo reports ω_peak as
// `omega0_fit` (the paper's ω₀ is "the frequency of the maximum of the broad peak") and ω_d as
// `omega0_acf`.
//
// Units: ω in rad/t_g, t in t_g, PSD in d² t_g.
#pragma once

#include <cstddef>
#include <vector>

#include "lfo/model/spectrum.hpp"

namespace lfo::model {

// OscillatorFitOptions and OscillatorFit: spectrum.hpp (find_peak carries the fit).

/// Least squares of log P over the raw DFT bins of the peak region (GSL trust region). The
/// bins of an ensemble average P̄ are χ²-distributed around the true PSD, so log P̄ scatters with
/// a constant bias and variance: a log-space fit is unbiased in the shape (the bias enters P_L
/// only). Throws InputError when the LFO window is empty (as find_peak).
OscillatorFit fit_oscillator_spectrum(const Spectrum& s, double omega_drive, const OscillatorFitOptions& opt = {});

/// The autocovariance of a series, band-limited below `omega_cut` (rad/t_g; ≤ 0: no limit):
/// Fourier-filtered (zero-padded to avoid wrap-around), so the drive line and its harmonics
/// (ω ≥ ω_f) do not enter when omega_cut = ω_f/2. C[k] at lag k dt for k = 0 … max_lag,
/// normalised by the overlap K − k (unbiased). Throws InputError for fewer than 16 samples or
/// max_lag ≥ K.
struct Autocovariance {
  std::vector<double> c;  ///< [d²]
  double dt = 1.0;        ///< lag step [t_g]
};
Autocovariance autocovariance(const TimeSeries& z, double omega_cut, std::size_t max_lag);

/// The mean of autocovariances on the same lags (an ensemble).
Autocovariance average(const std::vector<const Autocovariance*>& a);

struct AcfFit {
  double omega = 0;     ///< ω_d [rad/t_g]
  double tau = 0;       ///< decay time τ [t_g]
  double amplitude = 0; ///< a in C(t)/C(0) = a e^{−t/τ}[…] (< 1 when fast noise adds to C(0))
  double Q = 0;         ///< ω_n τ/2 with ω_n = √(ω_d² + 1/τ²)
  double max_lag = 0;   ///< the fitted lags (0, max_lag] [t_g]
  bool ok = false;
};

/// Fits C(t)/C(0) = a e^{−t/τ}[cos ω t + sin(ω t)/(ω τ)] over lags (0, max_lag], lag 0 left out
/// (uncorrelated fast noise adds to C(0) only), started from (ω_guess, τ_guess). The lags used
/// reach `lag_taus` τ_guess (at least `min_periods` periods 2π/ω_guess) within the series' lags.
AcfFit fit_autocorrelation(const Autocovariance& a, double omega_guess, double tau_guess, double lag_taus = 4.0,
                           double min_periods = 2.0);

}  // namespace lfo::model
