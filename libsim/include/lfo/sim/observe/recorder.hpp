// What a run records at its sample times (physics.md §6): one observer per quantity
// (observer.hpp gives the interface).
//   * series.hpp        z_cm(t), z_w(t), the stroboscopic samples, the two-phase counts;
//   * floor_stress.hpp  the floor's momentum transfer σ_b(t) (physics.md §7.1);
//   * profiles.hpp      the lab, floor-frame and centred z profiles;
//   * fields.hpp        the 2-D (x, z) fields (output.fields);
//   * snapshots.hpp     VTK snapshots (output.snapshot_interval);
//   * moments.hpp       the summary's window moments (T, T_rot, z_cm mean and spread, Z);
//   * phase_observer.hpp the phase classification's raw material (output.phase).
// The recorder reads the engine's state once per sample (positions extrapolated by free flight,
// in the particles' initial numbering), computes z_cm once, and hands the view to each observer;
// it checkpoints them as named sections and has each write its part of run.h5.
#pragma once

#include <filesystem>
#include <memory>
#include <vector>

#include "lfo/sim/observe/fields.hpp"
#include "lfo/sim/observe/floor_stress.hpp"
#include "lfo/sim/observe/heat_flux.hpp"
#include "lfo/sim/observe/moments.hpp"
#include "lfo/sim/observe/observer.hpp"
#include "lfo/sim/observe/phase_observer.hpp"
#include "lfo/sim/observe/profiles.hpp"
#include "lfo/sim/observe/series.hpp"
#include "lfo/sim/observe/snapshots.hpp"

namespace lfo::sim {
class Simulation;
}

namespace lfo::sim::observe {

class Recorder {
 public:
  /// `snapshot_dir` empty: no snapshots are written.
  explicit Recorder(const Params& p, std::filesystem::path snapshot_dir = {});

  /// The sample hook: records the state of `sim` at its current time.
  void sample(const Simulation& sim);

  const SeriesObserver& series() const { return *series_; }
  const FloorStressObserver& floor_stress() const { return *floor_stress_; }
  const ProfilesObserver& profiles() const { return *profiles_; }
  const MomentsObserver& moments() const { return *moments_; }
  /// The 2-D fields (with output.fields), else null.
  const FieldsObserver* fields() const { return fields_; }
  /// The phase-classification observer (with output.phase), else null.
  const PhaseObserver* phase() const { return phase_; }
  const HeatFluxObserver* heat_flux() const { return heat_flux_; }  ///< null unless output.heat_flux
  const SnapshotObserver& snapshots() const { return *snapshots_; }
  /// Adds an observer of the caller's (an analysis code's own quantity, written to run.h5 by
  /// write_outputs and kept in checkpoints under its own section names). Add it before the first
  /// sample, and in the same order to the recorder a checkpoint is restored into. Returns it.
  template <class O>
  O& add_observer(std::unique_ptr<O> o) {
    return *add(std::move(o));
  }
  std::int64_t samples() const { return static_cast<std::int64_t>(series_->samples()); }

  void save(io::SectionWriter& w) const;
  /// Restores every observer, each checked against the config and the restored series.
  /// `sim` is the engine restored from the same checkpoint: the series must hold as many samples
  /// as its sample counter says were taken, and every sum fit its N and its bound on speeds.
  void restore(const io::SectionReader& r, const Simulation& sim);
  /// Has every observer write its datasets into the run file's root group.
  void write(const io::H5Group& file) const;

 private:
  template <class O>
  O* add(std::unique_ptr<O> o) {
    O* raw = o.get();
    observers_.push_back(std::move(o));
    return raw;
  }
  double period_;
  std::vector<std::unique_ptr<Observer>> observers_;  // in order of sampling, saving and writing
  SeriesObserver* series_;
  FloorStressObserver* floor_stress_;
  ProfilesObserver* profiles_;
  MomentsObserver* moments_;
  FieldsObserver* fields_ = nullptr;
  PhaseObserver* phase_ = nullptr;
  HeatFluxObserver* heat_flux_ = nullptr;
  SnapshotObserver* snapshots_;
  std::vector<Vec3> r_, v_, w_;  // the state at the sample, read once (scratch, not state)
};

}  // namespace lfo::sim::observe
