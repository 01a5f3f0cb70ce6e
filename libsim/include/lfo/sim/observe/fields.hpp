// The 2-D fields in (x, z) (Fig. 7 of the paper): number density, mean velocity and T_g in bins
// of output.field_bin, averaged over y and over the field window (output.field_window from the
// transient's end; 0: the whole run). Lab frame. run.h5: /fields (with output.fields).
#pragma once

#include <cstdint>
#include <vector>

#include "lfo/sim/observe/observer.hpp"

namespace lfo::sim::observe {

class FieldsObserver final : public Observer {
 public:
  explicit FieldsObserver(const Params& p);
  void sample(const SampleView& s) override;
  void save(io::SectionWriter& w) const override;
  void restore(const io::SectionReader& r, const RestoreContext& c) override;
  void write(const io::H5Group& file) const override;

  std::int64_t samples() const { return samples_; }
  std::int32_t nx() const { return nx_; }
  double bin() const { return bin_; }
  double z0() const { return z0_; }
  const std::vector<FieldBin>& bins() const { return bins_; }  ///< row-major [z][x]

 private:
  double bin_, z0_, window_end_, ly_;
  std::int32_t nx_;
  std::int64_t samples_ = 0;
  std::vector<FieldBin> bins_;
};

}  // namespace lfo::sim::observe
