// Snapshots: the particles' state as legacy VTK polydata (ParaView opens it as it is: Point
// Gaussian, radius 0.5) at the first sample at or after each snapshot time transient + k Δt_s,
// into snapshots/snapshot-NNNNNN.vtk. Nothing in run.h5.
#pragma once

#include <cstdint>
#include <filesystem>

#include "lfo/sim/observe/observer.hpp"

namespace lfo::sim::observe {

class SnapshotObserver final : public Observer {
 public:
  SnapshotObserver(const Params& p, std::filesystem::path dir);
  void sample(const SampleView& s) override;
  void save(io::SectionWriter& w) const override { w.put("snapshots.next", next_); }
  void restore(const io::SectionReader& r, const RestoreContext& c) override;
  void write(const io::H5Group&) const override {}
  std::int64_t written() const { return next_; }

 private:
  std::filesystem::path dir_;
  double start_, interval_, inertia_;
  std::int64_t next_ = 0;  ///< index of the next snapshot
};

}  // namespace lfo::sim::observe
