// Power spectra of z_cm(t) and the LFO peak (physics.md §6.2–6.4).
//
// Units: frequencies are angular, in rad/t_g (the models' unit), with the drive frequency ω given
// so that ω₀/ω and f₀ = ω₀/2π can be reported too. PSD in d² t_g (one-sided, see Spectrum).
// Input: a uniformly sampled series (TimeSeries).
#pragma once

#include <cstddef>
#include <vector>

namespace lfo::model {

/// A uniformly sampled series: values[k] at t0 + k dt.
struct TimeSeries {
  std::vector<double> values;
  double dt = 1.0;  ///< sampling interval [t_g]
  double t0 = 0.0;
};

/// One-sided power spectral density on the DFT grid ω_j = 2πj/(K Δt), 0 < j < K/2:
/// P_j = (2Δt/K)|Z_j|², Z_j = Σ_k δz_k e^{−2πijk/K}, δz = z − mean(z) (physics.md §6.2).
struct Spectrum {
  std::vector<double> omega;  ///< [rad/t_g]
  std::vector<double> psd;    ///< [d² t_g]
  std::size_t length = 0;     ///< K, the series length
  double dt = 1.0;            ///< sampling interval [t_g]
  double domega() const { return omega.size() > 1 ? omega[1] - omega[0] : 0.0; }
};

/// The PSD of a series (FFTW, any length). Throws InputError (models.hpp) for fewer than 16
/// samples or a non-finite value.
Spectrum power_spectrum(const TimeSeries& z);

/// The ensemble average (1/R) Σ P^(r) of spectra on the same grid.
Spectrum average(const std::vector<Spectrum>& spectra);
Spectrum average(const std::vector<const Spectrum*>& spectra);

/// Log-binned smoothing [PROPOSAL, physics.md §6.2]: `bins_per_decade` bins, bins holding fewer
/// than `min_points` DFT bins merged with the next; the DFT bins within ±`exclude_bins` of the
/// drive line ω and its harmonics nω are left out (omega_drive ≤ 0: none excluded).
struct Smoothed {
  std::vector<double> omega;  ///< mean ω of the DFT bins in the log bin
  std::vector<double> psd;    ///< their mean PSD
  std::vector<double> lo, hi; ///< the lowest and highest DFT frequency in the log bin
};
Smoothed log_bin(const Spectrum& s, double omega_drive, int bins_per_decade = 30, int min_points = 3, int exclude_bins = 3);

/// Whether DFT bin j lies within ±`exclude_bins` bins of a drive line nω (n ≥ 1) [PROPOSAL §6.2].
bool near_drive_line(const Spectrum& s, std::size_t j, double omega_drive, int exclude_bins = 3);

/// The LFO window [10 Δω, ω/2] of physics.md §6.2, where ω₀ is sought [rad/t_g]. Throws
/// InputError for a drive frequency that is not > 0.
struct LfoWindow {
  double lo = 0, hi = 0;
};
LfoWindow lfo_window(const Spectrum& s, double omega_drive);

/// Index of the largest smoothed point inside the window; throws InputError when the window
/// holds none (the series is too short for the drive).
std::size_t window_argmax(const Smoothed& sm, const LfoWindow& w);

/// Options of the spectral fit [PROPOSAL].
struct OscillatorFitOptions {
  /// The fit uses the raw DFT bins of the peak region: the contiguous range around the smoothed
  /// spectrum's maximum where the smoothed PSD stays ≥ `window_fraction` × its maximum, clipped
  /// to the LFO window [10 Δω, ω/2]. The LFO's high-frequency side falls faster than ω⁻⁴ and its
  /// low-frequency side carries more than the oscillator's plateau, so a fit over the whole
  /// window is pulled off the peak; the peak region is where the oscillator describes the data.
  double window_fraction = 0.25;
};

struct OscillatorFit {
  double omega_n = 0, gamma = 0, PL = 0;  ///< fitted parameters [rad/t_g, rad/t_g, d² t_g]
  double peak = 0;                        ///< √(ω_n² − γ²/2) [rad/t_g]
  double Q = 0;                           ///< ω_n/γ
  double window_lo = 0, window_hi = 0;    ///< the fitted range [rad/t_g]
  std::size_t points = 0;                 ///< DFT bins fitted
  bool ok = false;                        ///< converged, underdamped (a peak exists), finite
};

/// The broad LFO peak (physics.md §6.2, §6.3, §6.4).
struct LfoPeak {
  double omega0 = 0.0;       ///< ω₀ at the maximum of the smoothed spectrum in [10 Δω, 0.5 ω] [rad/t_g]
  double peak_psd = 0.0;     ///< P̄_s(ω₀)
  double low_psd = 0.0;      ///< P_low: mean of the smoothed spectrum over [10 Δω, ω₀/5] (NaN: window empty, series too short)
  double I0 = 0.0;           ///< P̄_s(ω₀)/P_low − 1 [PROPOSAL §6.3] (NaN without P_low)
  double I0_log = 0.0;       ///< log10(P̄_s(ω₀)/P_low)
  double plateau_slope = 0.0;  ///< log-log slope over the P_low window
  bool plateau_ok = false;   ///< |slope| < 0.3
  double bin_lo = 0.0, bin_hi = 0.0;  ///< the DFT frequencies the argmax's log bin spans: its resolution
  /// The argmax is the window's lowest smoothed point: the spectrum falls from 10 Δω upwards, so
  /// the maximum is a trend or a slow state change, not a peak.
  bool at_window_edge = false;
  // Damped-oscillator fit P = P_L ω_n⁴/((ω_n² − ω²)² + γ² ω²) of the peak region
  // (fit_oscillator_spectrum, lfo_fit.hpp) [PROPOSAL].
  double fit_omega_n = 0.0, fit_gamma = 0.0, fit_PL = 0.0;
  double fit_peak = 0.0;     ///< sqrt(ω_n² − γ²/2), the fitted peak [rad/t_g]
  bool fit_ok = false;
  OscillatorFit fit;         ///< the whole fit (fit_* above are its fields, kept for earlier users)
};

/// Finds the LFO peak of a spectrum driven at omega_drive (rad/t_g). Throws InputError when the
/// window [10 Δω, 0.5 ω] holds no smoothed point.
LfoPeak find_peak(const Spectrum& s, double omega_drive, int bins_per_decade = 30, const OscillatorFitOptions& fit = {});

/// Population standard deviation (A₀ = σ(z_cm), physics.md §6.4) and mean.
double mean(const std::vector<double>& x);
double population_std(const std::vector<double>& x);

}  // namespace lfo::model
