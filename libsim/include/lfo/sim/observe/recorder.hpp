// What a run records at its sample times (physics.md §6): one observer per quantity.
//   * Series: z_cm(t), the wall position z_w(t), and per sample the two-phase counts libmodel
//     needs (particles below z_cm; particles between z_cm and the cluster top for each free-flight
//     gap criterion g_free, §6.6), plus the stroboscopic series at t = (n + 1/4) T.
//   * Profiles, averaged over the samples, in the lab frame (z) and in the floor frame (z − z_w):
//     packing fraction φ from exact sphere–slab volumes, number density from centre counts, mean
//     velocity, translational granular temperature T_g = (m/3)⟨|v − V(z)|²⟩ with V the
//     window-averaged velocity of the bin (§6.5; the paper's literal formula gives 2 T_g and is
//     written too), rotational temperature I⟨|w|²⟩/3.
//   * The centred profile ρ*(ζ) = ⟨n(z − z_cm(t))⟩ (number units, §6.6).
//   * 2-D fields in (x, z), averaged over y and the field window: density, velocity, T_g (Fig. 7).
//   * Snapshots (legacy VTK, opened by ParaView as it is) every snapshot_interval.
//   * The phase-classification observer (phase_observer.hpp), with output.phase.
// Units: lengths in d, times in t_g, densities per d³, velocities in d/t_g; lab frame unless said.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "lfo/sim/io/blob.hpp"
#include "lfo/sim/observe/phase_observer.hpp"
#include "lfo/sim/params.hpp"

namespace lfo::sim {
class Simulation;
}

namespace lfo::sim::observe {

/// Sums per bin of a z profile; the bins grow on demand at either end.
struct ProfileBin {
  double count = 0;   ///< particle centres in the bin (summed over samples)
  double volume = 0;  ///< sphere volume inside the bin [d³] (summed over samples)
  double vx = 0, vy = 0, vz = 0, v2 = 0, Iw2 = 0;
};

class Profile {
 public:
  Profile() = default;
  Profile(double bin, double origin) : bin_(bin), origin_(origin) {}
  /// Adds a particle with centre at height z (in this profile's frame).
  void add(double z, double vx, double vy, double vz, double Iw2, bool with_volume);
  double bin() const { return bin_; }
  /// Lower edge of stored bin k.
  double edge(std::size_t k) const { return origin_ + static_cast<double>(first_ + static_cast<std::int64_t>(k)) * bin_; }
  const std::vector<ProfileBin>& bins() const { return bins_; }
  void save(io::BlobWriter& w) const;
  void restore(io::BlobReader& r);

 private:
  ProfileBin& at(std::int64_t k);
  double bin_ = 0.25, origin_ = 0.0;
  std::int64_t first_ = 0;  ///< index of bins_[0]
  std::vector<ProfileBin> bins_;
};

class Recorder {
 public:
  /// `snapshot_dir` empty: no snapshots are written.
  Recorder(const Params& p, std::filesystem::path snapshot_dir = {});

  /// The sample hook: records the state of `sim` at its current time.
  void sample(const Simulation& sim);

  // Series, one entry per sample.
  const std::vector<double>& time() const { return time_; }
  const std::vector<double>& z_cm() const { return zcm_; }
  /// Cumulative vertical impulse of the floor and of the side walls at each sample [m d/t_g].
  const std::vector<double>& floor_impulse() const { return floor_imp_; }
  const std::vector<double>& side_impulse() const { return side_imp_; }
  const std::vector<double>& wall_z() const { return wall_; }
  const std::vector<std::int32_t>& n_below() const { return n_below_; }
  /// Particles with z_cm < z ≤ z_top, per sample, for g_free[g]: entry [k * G + g].
  const std::vector<std::int32_t>& n_solid() const { return n_solid_; }
  const std::vector<double>& g_free() const { return g_free_; }
  /// Indices of the samples at the wall's maximum, t = (n + 1/4) T.
  const std::vector<std::int64_t>& stroboscopic() const { return strobe_; }
  std::int64_t samples() const { return static_cast<std::int64_t>(time_.size()); }

  const Profile& lab() const { return lab_; }
  const Profile& floor_frame() const { return floor_; }
  const Profile& centred() const { return centred_; }
  std::int64_t field_samples() const { return field_samples_; }
  std::int32_t field_nx() const { return fnx_; }
  double field_bin() const { return fbin_; }
  double field_z0() const { return fz0_; }
  const std::vector<FieldBin>& field() const { return field_; }  ///< row-major [z][x]
  std::int64_t snapshots_written() const { return snap_k_; }
  /// The phase-classification observer (with output.phase), else null.
  const PhaseObserver* phase() const { return p_.output.phase ? &phase_ : nullptr; }

  void save(io::BlobWriter& w) const;
  void restore(io::BlobReader& r);

 private:
  void write_snapshot(const Simulation& sim) const;

  Params p_;
  std::filesystem::path snap_dir_;
  double inertia_;
  std::vector<double> time_, zcm_, wall_, floor_imp_, side_imp_;
  std::vector<std::int32_t> n_below_, n_solid_;
  std::vector<double> g_free_;
  std::vector<std::int64_t> strobe_;
  Profile lab_, floor_, centred_;
  // Fields.
  double fbin_ = 1.0, fz0_ = 0.0, fx0_ = 0.0;
  std::int32_t fnx_ = 1;
  std::int64_t field_samples_ = 0;
  std::vector<FieldBin> field_;
  // Snapshots.
  std::int64_t snap_k_ = 0;
  PhaseObserver phase_;
  // Scratch (not state).
  std::vector<double> heights_;
  std::vector<Vec3> r_, v_, w_;  // the state at the sample, read once
};

}  // namespace lfo::sim::observe
