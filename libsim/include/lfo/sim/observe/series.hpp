// The sample series (physics.md §6): z_cm(t), the wall position z_w(t), the stroboscopic samples
// at t = (n + 1/4) T, and the two-phase counts libmodel needs (§6.6) [PROPOSAL]: particles below
// z_cm, and between z_cm and the cluster top for each free-flight gap criterion g_free (the top
// is the height below the first gap wider than g_free, walking up from z_cm). run.h5: /series.
#pragma once

#include <cstdint>
#include <vector>

#include "lfo/sim/observe/observer.hpp"

namespace lfo::sim::observe {

class SeriesObserver final : public Observer {
 public:
  explicit SeriesObserver(const Params& p);
  void sample(const SampleView& s) override;
  void save(io::SectionWriter& w) const override;
  void restore(const io::SectionReader& r, const RestoreContext& c) override;
  void write(const io::H5Group& file) const override;

  const std::vector<double>& time() const { return time_; }
  const std::vector<double>& z_cm() const { return zcm_; }
  const std::vector<double>& wall_z() const { return wall_; }
  const std::vector<std::int32_t>& n_below() const { return n_below_; }
  /// Particles with z_cm < z ≤ z_top, per sample, for g_free[g]: entry [k * G + g].
  const std::vector<std::int32_t>& n_solid() const { return n_solid_; }
  const std::vector<double>& g_free() const { return g_free_; }
  /// Indices of the samples at the wall's maximum, t = (n + 1/4) T.
  const std::vector<std::int64_t>& stroboscopic() const { return strobe_; }
  std::size_t samples() const { return time_.size(); }

 private:
  std::int64_t max_samples_;
  double t_first_, dt_;           // the sample times t_k = t_first + k dt (a restored series is checked against them)
  double wall_reach_, z_top_;     // |z_w| ≤ A; heights below the cell grid's cap
  std::int32_t n_;                // N
  std::vector<double> time_, zcm_, wall_;
  std::vector<std::int32_t> n_below_, n_solid_;
  std::vector<double> g_free_;
  std::vector<std::int64_t> strobe_;
  std::vector<double> heights_;  // scratch
  // n_solid's buckets of the heights above z_cm, the smallest gap wide (scratch; series.cpp).
  struct Bucket {
    double lo, hi;
    std::int32_t count;
  };
  std::vector<Bucket> buckets_;
  void count_solid(double z_cm);
  void count_solid_sorted(double z_cm);
};

}  // namespace lfo::sim::observe
