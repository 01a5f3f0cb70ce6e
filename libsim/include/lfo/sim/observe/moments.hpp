// The summary moments of the measured window (summary.json; physics.md T5): ⟨|v|²⟩ and ⟨I|w|²⟩
// over the samples and particles (lab frame), the mean and variance of z_cm (Welford), and the
// engine's pair-collision count and virial Σ r_ij·Δp at the window's start, from which the
// summary takes their change over the window (collision rate, collisional pressure). Nothing in
// run.h5.
#pragma once

#include <cstdint>

#include "lfo/sim/observe/observer.hpp"

namespace lfo::sim::observe {

class MomentsObserver final : public Observer {
 public:
  explicit MomentsObserver(const Params& p) : inertia_(moment_of_inertia(p)) {}
  void sample(const SampleView& s) override;
  void save(io::SectionWriter& w) const override;
  void restore(const io::SectionReader& r, const RestoreContext& c) override;
  void write(const io::H5Group&) const override {}

  std::uint64_t samples() const { return samples_; }
  double sum_v2() const { return sum_v2_; }    ///< Σ over samples and particles of |v|² [d²/t_g²]
  double sum_Iw2() const { return sum_Iw2_; }  ///< Σ of I |w|²
  double z_cm_mean() const { return zcm_mean_; }
  double z_cm_m2() const { return zcm_m2_; }   ///< Σ (z_cm − mean)²
  /// The engine's counters at the first sample (the window's start); zero before it.
  std::uint64_t pair_collisions_at_start() const { return pairs0_; }
  double virial_at_start() const { return virial0_; }

 private:
  double inertia_;
  std::uint64_t samples_ = 0, pairs0_ = 0;
  double sum_v2_ = 0, sum_Iw2_ = 0, zcm_mean_ = 0, zcm_m2_ = 0, virial0_ = 0;
};

}  // namespace lfo::sim::observe
