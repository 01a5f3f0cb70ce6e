// The raw material of the automatic phase classification (physics.md §8) [PROPOSAL], recorded at
// every sample after the transient; libmodel (lfo/model/phase.hpp) turns it into the indicators
// and the label. Frames: the floor frame z' = z − z_w(t), velocities relative to the floor.
//   * phase-resolved packing fraction near the floor: φ_bot(p), the sphere volume in the slab
//     z' ∈ [a, a + 2] per slab volume, in 40 bins of the phase over two drive periods,
//     p = (t mod 2T)/T ∈ [0, 2) [PROPOSAL: §8 says 20 bins over T; a period-doubled bed lands in
//     every other cycle, and over one period its landings average to half their density];
//   * floor-frame (x, z') fields (averaged over y) summed per window of `window` t_g: counts,
//     velocity sums and |v|² sums, from which libmodel gets φ(x) of the dense layer (H), the mean
//     flow (K_mf), the rolls (R) and their persistence window by window;
//   * the stroboscopic local bed height h(x, n) at t = (n + 1/4) T: the mean z' of the upper half
//     of the particles in each x bin (C2 and the x-mode of undulations);
//   * the total kinetic energy (translational + rotational) at every sample (κ at the strobes).
// Units: d, t_g, m = 1.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include "lfo/sim/observe/observer.hpp"

namespace lfo::sim::observe {

class PhaseObserver final : public Observer {
 public:
  static constexpr int kPhaseBins = 40;  ///< bins of the phase over two drive periods

  explicit PhaseObserver(const Params& p);

  void sample(const SampleView& s) override;
  void save(io::SectionWriter& w) const override;
  /// Restores and checks the sizes against the config and the series (a forged checkpoint is refused).
  void restore(const io::SectionReader& r, const RestoreContext& c) override;
  /// /phase, and /series/kinetic_energy.
  void write(const io::H5Group& file) const override;

  // Phase-resolved near-floor packing: sums of φ_bot over the samples in each phase bin.
  const std::vector<double>& phi_bot_sum() const { return phi_bot_sum_; }
  const std::vector<std::int64_t>& phi_bot_samples() const { return phi_bot_n_; }
  // Windowed floor-frame fields: window w holds rows iz (z' ∈ [iz h, (iz + 1) h)) × columns ix,
  // stored [iz][ix], as many rows as its highest particle needed.
  double bin() const { return bin_; }
  double window() const { return window_; }
  std::int32_t nx() const { return nx_; }
  const std::vector<std::vector<FieldBin>>& windows() const { return windows_; }
  const std::vector<std::int64_t>& window_samples() const { return window_n_; }
  /// h(x, n): one row of nx() heights per stroboscopic sample (NaN where a bin holds no particle).
  const std::vector<double>& bed_height() const { return bed_height_; }
  const std::vector<double>& kinetic_energy() const { return kinetic_; }  ///< per sample [m d²/t_g²]


 private:
  Params p_;
  double inertia_, bin_, window_;
  std::int32_t nx_;
  std::vector<double> phi_bot_sum_;
  std::vector<std::int64_t> phi_bot_n_;
  std::vector<std::vector<FieldBin>> windows_;
  std::vector<std::int64_t> window_n_;
  std::vector<double> bed_height_, kinetic_;
  std::vector<std::vector<double>> column_z_;  // scratch
};

}  // namespace lfo::sim::observe
