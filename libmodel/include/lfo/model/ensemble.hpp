// Ensembles of runs: grouping, the averaged spectrum, ω₀ three ways (argmax, damped-oscillator
// fit, autocorrelation fit) with errors from resampling the runs, the two-phase inputs, every
// model and the consistency diagnostics (physics.md §6.2–6.6, §7; docs/model.md). Usable by any
// analysis code: the input is RunData (read_run or built in memory), not the simulator.
//
// Units: ω in rad/t_g, heights in d, ρ in particles per d³, m in particles per d².
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "lfo/model/cushion.hpp"
#include "lfo/model/fits.hpp"
#include "lfo/model/lfo_fit.hpp"
#include "lfo/model/run_data.hpp"
#include "lfo/model/spectrum.hpp"
#include "lfo/model/twophase.hpp"

namespace lfo::model {

/// How errors are estimated from an ensemble's runs: the jackknife (leave one run out; the
/// default, deterministic) or the bootstrap (resample runs with replacement, seeded).
enum class Resampling { jackknife, bootstrap };

struct EnsembleOptions {
  double gamma = 1.67;  ///< adiabatic index of the thermodynamic and cushion models (paper: 1.67)
  Resampling resampling = Resampling::jackknife;
  std::size_t bootstrap_samples = 200;
  std::uint64_t bootstrap_seed = 1;
  /// Fractions f of the cushion's edge (physics.md §7.5); the first is the primary one.
  std::vector<double> cushion_fractions{0.5, 0.4, 0.6};
  double cushion_smoothing = 1.0;  ///< the profile's averaging window for the cushion [d] (cushion.hpp)
  OscillatorFitOptions fit;
  double resolved_level = 0.99;  ///< confidence of the LFO peak test (test_peak, spectrum.hpp)
  /// One run's errors [PROPOSAL, docs/model.md "One run's errors"]: its record cut into this many
  /// consecutive blocks, jackknifed as if they were runs (0 or 1: none). The blocks are
  /// independent realisations where each is much longer than the LFO's decay time τ.
  std::size_t error_blocks = 4;
  bool integrate_odes = true;  ///< ω₀ of the forced oscillator and the full equation (CVODE; the slow part)
};

/// A number with its standard error from resampling; no error when it is unknown (one run, or a
/// resample on which the quantity could not be computed). Never a made-up zero.
struct Quantity {
  std::string key;    ///< the public name (lfo-model fit --json)
  double value = 0;   ///< NaN when it could not be computed (see warnings)
  std::optional<double> error;
  std::string unit;
};

struct EnsembleAnalysis {
  // Identity.
  std::vector<std::filesystem::path> dirs;
  std::vector<std::int64_t> seeds;  ///< −1 where a run folder did not record its seed
  std::string ensemble_key;
  double S = 0, A = 0, omega_f = 0, g = 1, n = 0, lx = 0, ly = 0;
  Resampling resampling = Resampling::jackknife;
  double gamma = 1.67;

  // Every scalar, in report order, with its error. Keys: docs/model.md.
  std::vector<Quantity> quantities;
  const Quantity& at(std::string_view key) const;  ///< throws std::out_of_range for an unknown key
  double value(std::string_view key) const { return at(key).value; }

  /// Where the errors come from: "runs" (resampling the ensemble's runs), "blocks" (one run's
  /// record cut into `error_blocks` blocks: the scatter of its series only; whatever rests on the
  /// run-averaged centred profile gets no error) or "none" (every error null).
  std::string error_source = "none";
  std::size_t error_blocks = 0;

  // The pieces behind them (full ensemble).
  Spectrum spectrum;  ///< the averaged PSD (periodograms of the whole records)
  Spectrum welch;     ///< the averaged Welch estimate (welch(), segment welch_segment_length()), with its dof
  Smoothed welch_smoothed;  ///< its log-binned smoothing
  PeakTest peak_test;       ///< the LFO peak against the low-frequency level, on `welch`
  Smoothed smoothed;
  LfoPeak peak;
  OscillatorFit fit;
  AcfFit acf;
  Autocovariance autocovariance;  ///< the averaged, band-limited autocovariance used by the ACF fit
  TwoPhase two_phase;             ///< run means (m_s per g_free)
  std::vector<double> g_free;
  BinnedProfile centred;          ///< the averaged ρ*(ζ)
  std::vector<Cushion> cushions;  ///< one per cushion fraction that could be computed
  std::vector<double> omega0_fft_per_run;
  double omega0_ode = 0;                         ///< the forced oscillator integrated (NaN: no drive)
  std::optional<double> omega0_full_equation;    ///< paper-literal (§7.3)
  std::optional<double> omega0_full_equation_corrected;
  std::string omega0_full_equation_note, omega0_full_equation_corrected_note;  ///< why there is none (empty: there is one)
  bool fft_fit_disagree = false;  ///< |argmax − fit| exceeds the argmax's log bin
  /// An LFO peak is resolved: the argmax is not the window's lowest point (peak.at_window_edge),
  /// the damped-oscillator fit converged, and the Welch estimate's peak stands above its
  /// low-frequency level at `resolved_level` confidence (peak_test). When false, omega0_fft is not
  /// an ω₀ (a trend, a state change, a bed without an LFO, or a record too short to tell);
  /// power_laws leaves such ensembles out.
  bool lfo_resolved = false;
  std::vector<std::string> warnings;
};

/// Groups runs into ensembles: equal ensemble keys (the resolved config without the seed).
/// Returns index lists in the order of first appearance. Throws InputError when the same folder
/// (resolved path) is given twice, or two runs of one ensemble have the same seed: the same
/// realisation would be counted twice.
std::vector<std::vector<std::size_t>> group_ensembles(const std::vector<RunData>& runs);

/// Analyses one ensemble (runs of one key). Throws InputError for an empty list, runs of
/// different keys, or a spectrum too short for its drive.
EnsembleAnalysis analyse_ensemble(const std::vector<const RunData*>& runs, const EnsembleOptions& opt = {});

/// Power laws y = a S^b across ensembles of one amplitude and box (≥ 3 values of S), weighted by the
/// errors where every point has one, over the ensembles with lfo_resolved: ω₀ from the argmax and the fit in rad/t_g and per drive
/// period (ω₀ T = 2π ω₀/ω, rad per period), and A₀ in d.
struct PowerLawRow {
  double A = 0, lx = 0, ly = 0;
  std::string quantity, unit;
  PowerLaw law;
};
std::vector<PowerLawRow> power_laws(const std::vector<EnsembleAnalysis>& ensembles);

}  // namespace lfo::model
