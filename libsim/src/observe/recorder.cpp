#include "lfo/sim/observe/recorder.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <sstream>

#include "lfo/sim/io/files.hpp"
#include "observe/slab.hpp"
#include "lfo/sim/simulation.hpp"

namespace lfo::sim::observe {

ProfileBin& Profile::at(std::int64_t k) {
  // 2^20 bins (≥ 1000 d at the smallest bin, 262000 d at the default 0.25 d; ~100 MB): beyond
  // that a height is a broken state, not physics.
  constexpr std::int64_t kMaxBins = std::int64_t{1} << 20;
  if (!bins_.empty() && (k < first_ + static_cast<std::int64_t>(bins_.size()) - kMaxBins || k >= first_ + kMaxBins))
    throw std::runtime_error("a profile would need more than 2^20 bins (a particle at " + std::to_string(origin_ + static_cast<double>(k) * bin_) +
                             " d): the state is broken");
  if (bins_.empty()) {
    first_ = k;
    bins_.resize(1);
  } else if (k < first_) {
    bins_.insert(bins_.begin(), static_cast<std::size_t>(first_ - k), ProfileBin{});
    first_ = k;
  } else if (k >= first_ + static_cast<std::int64_t>(bins_.size())) {
    bins_.resize(static_cast<std::size_t>(k - first_ + 1));
  }
  return bins_[static_cast<std::size_t>(k - first_)];
}

void Profile::add(double z, double vx, double vy, double vz, double Iw2, bool with_volume) {
  const auto k = static_cast<std::int64_t>(std::floor((z - origin_) / bin_));
  std::int64_t lo = k, hi = k, k1 = 0, k2 = -1;
  if (with_volume) {
    k1 = static_cast<std::int64_t>(std::floor((z - kRadius - origin_) / bin_));
    k2 = static_cast<std::int64_t>(std::floor((z + kRadius - origin_) / bin_));
    lo = std::min(lo, k1), hi = std::max(hi, k2);
  }
  // Grow the range only when a bin lies outside it (at() checks and extends), then index the bins
  // directly: the same sums in the same order as bin-by-bin at(), 13% fewer instructions of the
  // whole column run (callgrind).
  if (bins_.empty() || lo < first_ || hi >= first_ + static_cast<std::int64_t>(bins_.size())) at(lo), at(hi);
  ProfileBin& b = bins_[static_cast<std::size_t>(k - first_)];
  b.count += 1;
  b.vx += vx, b.vy += vy, b.vz += vz;
  b.v2 += vx * vx + vy * vy + vz * vz;
  b.Iw2 += Iw2;
  for (std::int64_t m = k1; m <= k2; ++m) {
    const double z1 = origin_ + static_cast<double>(m) * bin_;
    bins_[static_cast<std::size_t>(m - first_)].volume += slab_volume(z, z1, z1 + bin_);
  }
}

void Profile::save(io::BlobWriter& w) const {
  w.put(bin_);
  w.put(origin_);
  w.put(first_);
  w.put(bins_);
}

void Profile::restore(io::BlobReader& r) {
  const double bin = bin_, origin = origin_;
  r.get(bin_);
  r.get(origin_);
  r.get(first_);
  r.get(bins_);
  // A checkpoint's profile must be the one this config builds (issue #12.7: forged state).
  if (bin_ != bin || origin_ != origin || first_ < -(std::int64_t{1} << 40) || first_ > (std::int64_t{1} << 40))
    throw std::runtime_error("checkpoint state is inconsistent: a profile's binning differs from the config's");
}

Recorder::Recorder(const Params& p, std::filesystem::path snapshot_dir)
    : p_(p), snap_dir_(std::move(snapshot_dir)), inertia_(p.particles.inertia_factor * kRadius * kRadius),
      g_free_(p.output.g_free), phase_(p) {
  const double A = p.drive.shape == DriveShape::none ? 0.0 : p.drive.amplitude;
  // Lab bins start at the lowest floor position; floor-frame bins at the floor.
  lab_ = Profile(p.output.profile_bin, -A);
  floor_ = Profile(p.output.profile_bin, 0.0);
  centred_ = Profile(p.output.profile_bin, 0.0);
  fbin_ = p.output.field_bin;
  fz0_ = -A;
  fx0_ = 0.0;
  fnx_ = field_columns(p);
  const auto k = static_cast<std::size_t>(p.derived.samples);
  time_.reserve(k), zcm_.reserve(k), wall_.reserve(k), n_below_.reserve(k);
}

void Recorder::sample(const Simulation& sim) {
  const std::size_t n = sim.size();
  const double t = sim.time();
  const WallState w = sim.wall();
  // The state at the sample, read from the engine once (positions extrapolated by free flight)
  // and shared by the series, the profiles, the fields and the phase observer.
  r_.resize(n), v_.resize(n), w_.resize(n);
  for (std::size_t i = 0; i < n; ++i) r_[i] = sim.position(i), v_[i] = sim.velocity(i), w_[i] = sim.angular_velocity(i);
  double zsum = 0.0;
  for (std::size_t i = 0; i < n; ++i) zsum += r_[i].z;
  const double zcm = zsum / static_cast<double>(n);
  time_.push_back(t);
  zcm_.push_back(zcm);
  wall_.push_back(w.z);
  floor_imp_.push_back(sim.statistics().floor_impulse);
  side_imp_.push_back(sim.statistics().side_impulse);
  bool strobe = false;
  if (p_.derived.period > 0) {
    const double cycles = t / p_.derived.period;
    strobe = std::fabs(cycles - std::floor(cycles) - 0.25) < 1e-6;
    if (strobe) strobe_.push_back(static_cast<std::int64_t>(time_.size()) - 1);
  }
  if (p_.output.phase) phase_.sample(SampleView{t, w, r_, v_, w_}, strobe);

  // Two-phase counts (physics.md §6.6) [PROPOSAL]: below z_cm; above it up to the cluster top,
  // the height below the first gap wider than g_free walking up from z_cm.
  heights_.clear();
  std::int32_t below = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const double z = r_[i].z;
    if (z < zcm) ++below;
    else if (z > zcm) heights_.push_back(z);
  }
  std::sort(heights_.begin(), heights_.end());
  n_below_.push_back(below);
  for (double gap : g_free_) {
    double prev = zcm;
    std::int32_t solid = 0;
    for (double h : heights_) {
      if (h - prev > gap) break;
      prev = h;
      ++solid;
    }
    n_solid_.push_back(solid);
  }

  // Profiles and fields.
  const bool in_field_window = p_.output.fields && (p_.derived.field_window <= 0.0 ||
                                                    t < p_.derived.transient + p_.derived.field_window);
  if (in_field_window) ++field_samples_;
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3 &r = r_[i], &v = v_[i], &om = w_[i];
    const double Iw2 = inertia_ * norm2(om);
    lab_.add(r.z, v.x, v.y, v.z, Iw2, true);
    floor_.add(r.z - w.z, v.x, v.y, v.z - w.v, Iw2, true);
    centred_.add(r.z - zcm, v.x, v.y, v.z, Iw2, false);
    if (in_field_window) {
      const auto ix = std::clamp(static_cast<std::int32_t>(std::floor((r.x - fx0_) / fbin_)), 0, fnx_ - 1);
      const auto iz = std::max<std::int64_t>(0, static_cast<std::int64_t>(std::floor((r.z - fz0_) / fbin_)));
      const std::size_t idx = static_cast<std::size_t>(iz) * static_cast<std::size_t>(fnx_) + static_cast<std::size_t>(ix);
      if (idx >= field_.size()) field_.resize((static_cast<std::size_t>(iz) + 1) * static_cast<std::size_t>(fnx_));
      field_[idx].add(v.x, v.y, v.z);
    }
  }

  // Snapshots at the first sample at or after each snapshot time.
  const double dts = p_.derived.snapshot_interval;
  if (dts > 0 && !snap_dir_.empty() && t >= p_.derived.transient + static_cast<double>(snap_k_) * dts - 1e-9 * dts) {
    write_snapshot(sim);
    ++snap_k_;
    while (p_.derived.transient + static_cast<double>(snap_k_) * dts <= t) ++snap_k_;
  }
}

void Recorder::write_snapshot(const Simulation& sim) const {
  // Legacy VTK polydata: points with radius, velocity, angular velocity, kinetic energy and id;
  // ParaView opens it as it is (Point Gaussian representation, radius 0.5).
  const std::size_t n = sim.size();
  std::ostringstream os;
  os.precision(17);
  os << "# vtk DataFile Version 3.0\nlfo snapshot t = " << sim.time() << " t_g (lab frame, d = 1)\nASCII\nDATASET POLYDATA\n";
  os << "POINTS " << n << " double\n";
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3 r = sim.position(i);
    os << r.x << ' ' << r.y << ' ' << r.z << '\n';
  }
  os << "VERTICES " << n << ' ' << 2 * n << '\n';
  for (std::size_t i = 0; i < n; ++i) os << "1 " << i << '\n';
  os << "POINT_DATA " << n << "\nSCALARS radius double 1\nLOOKUP_TABLE default\n";
  for (std::size_t i = 0; i < n; ++i) os << kRadius << '\n';
  os << "VECTORS velocity double\n";
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3 v = sim.velocity(i);
    os << v.x << ' ' << v.y << ' ' << v.z << '\n';
  }
  os << "VECTORS angular_velocity double\n";
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3 w = sim.angular_velocity(i);
    os << w.x << ' ' << w.y << ' ' << w.z << '\n';
  }
  os << "SCALARS kinetic_energy double 1\nLOOKUP_TABLE default\n";
  for (std::size_t i = 0; i < n; ++i)
    os << 0.5 * norm2(sim.velocity(i)) + 0.5 * inertia_ * norm2(sim.angular_velocity(i)) << '\n';
  os << "SCALARS id int 1\nLOOKUP_TABLE default\n";
  for (std::size_t i = 0; i < n; ++i) os << i << '\n';
  char name[64];
  std::snprintf(name, sizeof name, "snapshot-%06lld.vtk", static_cast<long long>(snap_k_));
  io::write_file_atomic(snap_dir_ / name, os.str());
}

void Recorder::save(io::BlobWriter& w) const {
  w.put(time_);
  w.put(zcm_);
  w.put(wall_);
  w.put(floor_imp_);
  w.put(side_imp_);
  w.put(n_below_);
  w.put(n_solid_);
  w.put(g_free_);
  w.put(strobe_);
  lab_.save(w);
  floor_.save(w);
  centred_.save(w);
  w.put(field_samples_);
  w.put(field_);
  w.put(snap_k_);
  if (p_.output.phase) phase_.save(w);
}

void Recorder::restore(io::BlobReader& r) {
  r.get(time_);
  r.get(zcm_);
  r.get(wall_);
  r.get(floor_imp_);
  r.get(side_imp_);
  r.get(n_below_);
  r.get(n_solid_);
  r.get(g_free_);
  r.get(strobe_);
  lab_.restore(r);
  floor_.restore(r);
  centred_.restore(r);
  r.get(field_samples_);
  r.get(field_);
  r.get(snap_k_);
  const std::size_t K = time_.size();
  if (p_.output.phase) phase_.restore(r, K, strobe_.size());
  bool ok = zcm_.size() == K && wall_.size() == K && floor_imp_.size() == K && side_imp_.size() == K && n_below_.size() == K && n_solid_.size() == K * g_free_.size() &&
            g_free_ == p_.output.g_free && K <= static_cast<std::size_t>(p_.derived.samples) && field_samples_ >= 0 &&
            snap_k_ >= 0 && field_.size() % static_cast<std::size_t>(std::max(fnx_, 1)) == 0;
  for (std::int64_t s : strobe_) ok = ok && s >= 0 && static_cast<std::size_t>(s) < std::max<std::size_t>(K, 1);
  for (double x : zcm_) ok = ok && std::isfinite(x);
  if (!ok) throw std::runtime_error("checkpoint state is inconsistent: the recorded series do not fit the config");
}

}  // namespace lfo::sim::observe
