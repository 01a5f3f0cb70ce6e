// The z profiles (physics.md §6.5), summed over the samples and written as means:
//   * lab frame (z) and floor frame (z − z_w(t)): packing fraction φ from exact sphere–slab
//     volumes, number density from centre counts, mean velocity, translational granular
//     temperature T_g = (m/3)⟨|v − V(z)|²⟩ with V the window-averaged velocity of the bin (the
//     paper's literal formula gives 2 T_g and is written too), rotational temperature I⟨|w|²⟩/3;
//   * centred, ρ*(ζ) = ⟨n(z − z_cm(t))⟩ (number units, §6.6).
// run.h5: /profiles/{lab,floor,centred}; the run folder's profile_*.csv are copies.
#pragma once

#include <algorithm>
#include <cstdint>
#include <string>
#include <vector>

#include "lfo/sim/observe/observer.hpp"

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
  void save(io::SectionWriter& w, const std::string& name) const;
  void restore(const io::SectionReader& r, const std::string& name, const RestoreContext& c);

 private:
  ProfileBin& at(std::int64_t k);
  double bin_ = 0.25, origin_ = 0.0;
  std::int64_t first_ = 0;  ///< index of bins_[0]
  std::vector<ProfileBin> bins_;
};

class ProfilesObserver final : public Observer {
 public:
  explicit ProfilesObserver(const Params& p);
  void sample(const SampleView& s) override;
  void save(io::SectionWriter& w) const override;
  void restore(const io::SectionReader& r, const RestoreContext& c) override;
  void write(const io::H5Group& file) const override;

  const Profile& lab() const { return lab_; }
  const Profile& floor_frame() const { return floor_; }
  const Profile& centred() const { return centred_; }
  /// The run folder's quick-look copies: profile_lab.csv, profile_floor.csv, profile_centred.csv.
  std::string csv_lab() const;
  std::string csv_floor() const;
  std::string csv_centred() const;

 private:
  /// The samples the sums are divided by (at least one: an empty run writes zeros, not NaN).
  double mean_over() const { return static_cast<double>(std::max<std::int64_t>(1, samples_)); }
  double inertia_, area_;
  std::int64_t samples_ = 0;
  Profile lab_, floor_, centred_;
};

}  // namespace lfo::sim::observe
