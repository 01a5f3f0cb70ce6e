// Automatic phase classification of a vibrated granular bed (physics.md §8) [PROPOSAL;
// phenomenology from Eshuis et al., PRL 95, 258001 (2005) and Phys. Fluids 19, 123301 (2007),
// and Rivas, Luding & Thornton]. The indicators come from the run's phase observer (run.h5
// /phase, /profiles/floor, /series/kinetic_energy; docs/file-formats.md); the rules are applied
// in the spec's order, with every threshold a parameter (docs/phase.md says how they were set).
// Units: d, t_g, m = 1; heights in the floor frame z' = z − z_w(t).
#pragma once

#include <cstdint>
#include <limits>
#include <string>
#include <string_view>
#include <vector>

#include "lfo/model/twophase.hpp"

namespace lfo::model {

/// What the classifier reads of one run (filled by read_run from run.h5, or in memory).
struct PhaseData {
  bool present = false;              ///< false: the run recorded no phase observer
  double lx = 0, ly = 0;             ///< box [d]
  bool x_walls = true;               ///< side walls in x (false: periodic in x)
  BinnedProfile phi_floor;           ///< time-averaged packing fraction φ(z'), floor frame
  std::vector<double> phi_bot;       ///< φ in z' ∈ [a, a + 2] per phase bin (lfo-sim: 40 bins over 2T)
  double bin = 1.0;                  ///< side of the (x, z') field bins [d]
  std::size_t nx = 0, rows = 0;      ///< field columns and rows
  std::vector<double> window_samples;  ///< samples per window (W)
  /// Per window [w][z'][x]: number density [d⁻³], mean velocity (floor frame) [d/t_g], T_g.
  std::vector<double> density, vx, vy, vz, temperature;
  std::vector<double> bed_height;    ///< stroboscopic h(x, n) [n][x] [d] (NaN: empty bin)
  std::vector<double> strobe_kinetic;  ///< total kinetic energy at the stroboscopic samples
  std::size_t windows() const { return window_samples.size(); }
};

/// The indicators of physics.md §8 (NaN where a run cannot give one, e.g. H in a 1-bin box).
struct PhaseIndicators {
  static constexpr double nan = std::numeric_limits<double>::quiet_NaN();
  double z_max = nan;       ///< z' of the maximum of φ(z') [d]
  double phi_max = nan;     ///< φ(z'_max)
  double phi_bot = nan;     ///< mean φ over z' ∈ [a, a + 2]
  double phi_bot_max = nan; ///< max over the phase (over two periods) of φ_bot(p)
  double bed_doubling = nan;  ///< lag-1 correlation of the stroboscopic mean bed height: −1 for a bed bouncing with period 2T [PROPOSAL: not in §8]
  double density_inversion = nan;  ///< DI = φ_max/φ_bot
  double lift = nan;        ///< z'_max − a [d]
  double inhomogeneity = nan;      ///< H = std_x φ(x)/mean_x φ(x) over the dense layer |z' − z'_max| < 3, without
                                   ///< the bins that reach within a of a side wall (their centres have less room) [PROPOSAL]
  double mean_flow = nan;   ///< K_mf = ⟨|V|²⟩/⟨3 T_g/m⟩ over the dense layer
  int rolls = 0;            ///< R: sign changes of the smoothed V_z(x) at z'_max (whole window)
  std::vector<double> window_mean_flow, window_inhomogeneity;  ///< per window
  std::vector<int> window_rolls;
  int persistent_windows = 0;  ///< longest run of consecutive convective windows with the same R
  int windows = 0;             ///< the run's phase windows (output.phase_window each); 0: unknown (then as many as the rules need)
  double c2 = nan;          ///< period-doubling correlation ⟨δh(x,n) δh(x,n+1)⟩/⟨δh²⟩ (physics.md §8)
  double c2_2t = nan;       ///< the same two periods apart, ⟨δh(x,n) δh(x,n+2)⟩/⟨δh²⟩
  double c2_flight = nan;   ///< one flight apart: c2_2t for a bed bouncing with period 2T (bed_doubling < −0.5), else c2 [PROPOSAL: §8 uses c2]
  int x_mode = 0;           ///< dominant nonzero x-Fourier mode k of δh (k waves across l_x)
  double x_mode_share = nan;  ///< its share of the δh power
  double kurtosis = nan;    ///< κ of the stroboscopic kinetic energy (3 for a Gaussian): the smallest over the windows [PROPOSAL: §8 takes the whole series]
  double kurtosis_all = nan;  ///< κ of the whole stroboscopic series
};

/// The classifier's thresholds: physics.md §8's starting values, seven of them retuned on the runs
/// docs/phase.md names (marked "tuned"). Names are the keys of `lfo-model phase --set NAME=VALUE`.
struct PhaseThresholds {
  double gas_phi_max = 0.15;          ///< gas: φ_max below
  double gas_di = 1.2;                ///< gas: DI below
  double convection_mean_flow = 0.01; ///< convection: K_mf above (tuned; §8: 0.05)
  double convection_h = 0.15;         ///< convection: H above
  /// convection: consecutive windows with the same R ≥ 1. A run with fewer windows than this is
  /// judged on all the windows it has, and phase_rule says that the persistence was not tested.
  int convection_windows = 2;
  double undulation_c2 = -0.5;        ///< undulations: C2 one flight apart (c2_flight) below
  double undulation_mode_share = 0.3; ///< undulations: the dominant x-mode's power share above (tuned)
  double leidenfrost_di = 2.0;        ///< Leidenfrost: DI above
  double leidenfrost_lift = 3.0;      ///< Leidenfrost: z'_max − a above [d]
  double leidenfrost_phi_bot = 0.5;   ///< Leidenfrost: φ_bot^max below (tuned; §8: 0.2)
  double leidenfrost_mean_flow = 0.01;///< Leidenfrost: K_mf below (tuned; §8: 0.02)
  double leidenfrost_h = 0.15;        ///< Leidenfrost: H below, boxes with l_x ≥ min_width_h (tuned; §8: 0.1)
  double bursts_kurtosis = 5.0;       ///< bursts: κ above (otherwise a bouncing bed)
  double bed_phi_bot = 0.5;           ///< bouncing bed: φ_bot^max above (tuned; §8: 0.4)
  double bed_di = 1000.0;             ///< bouncing bed: DI below (tuned: off; §8: 1.5)
  double min_width_h = 10.0;          ///< H (and so convection) only counts for l_x ≥ this [d]
  double dense_half_width = 3.0;      ///< the dense layer |z' − z'_max| < this [d]
  int smoothing_bins = 5;             ///< running mean of V_z(x) before counting sign changes
  /// |V_z| below this fraction of √(3 T_g) of the dense layer counts as zero in the roll count
  /// [PROPOSAL: the spec counts every sign change; sampling noise alone makes some].
  double roll_noise = 0.1;

  /// Sets a threshold by name; throws InputError naming the allowed names or range.
  void set(std::string_view name, double value);
  static std::vector<std::string> names();
};

enum class Phase { bouncing_bed, bursts, undulations, leidenfrost, convection, gas, unclassified };
std::string_view to_string(Phase p);

struct PhaseResult {
  Phase phase = Phase::unclassified;
  PhaseIndicators indicators;
  std::string rule;  ///< which rule matched (or why none did), one line
};

/// The indicators of one run; throws InputError when `d` holds no phase observer.
PhaseIndicators phase_indicators(const PhaseData& d, const PhaseThresholds& t = {});
/// The rules of physics.md §8 in order: gas, convection, undulations, Leidenfrost, bursts, bouncing bed.
PhaseResult classify(const PhaseIndicators& ind, double lx, const PhaseThresholds& t = {});
inline PhaseResult classify(const PhaseData& d, const PhaseThresholds& t = {}) { return classify(phase_indicators(d, t), d.lx, t); }

}  // namespace lfo::model
