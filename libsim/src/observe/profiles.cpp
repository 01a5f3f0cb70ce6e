#include "lfo/sim/observe/profiles.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "lfo/sim/io/h5_write.hpp"
#include "observe/slab.hpp"

namespace lfo::sim::observe {
namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

/// Normalised columns of a z profile (physics.md §6.5).
struct ProfileColumns {
  std::vector<double> z, z_lower, count, number_density, packing_fraction, vx, vy, vz, temperature, temperature_literal,
      rotational_temperature;
};

ProfileColumns columns(const observe::Profile& prof, double samples, double base_area) {
  ProfileColumns c;
  const double h = prof.bin();
  for (std::size_t k = 0; k < prof.bins().size(); ++k) {
    const observe::ProfileBin& b = prof.bins()[k];
    c.z_lower.push_back(prof.edge(k));
    c.z.push_back(prof.edge(k) + 0.5 * h);
    c.count.push_back(b.count / samples);
    c.number_density.push_back(b.count / (samples * base_area * h));
    c.packing_fraction.push_back(b.volume / (samples * base_area * h));
    const double inv = b.count > 0 ? 1.0 / b.count : kNaN;
    const double Vx = b.vx * inv, Vy = b.vy * inv, Vz = b.vz * inv;
    c.vx.push_back(Vx), c.vy.push_back(Vy), c.vz.push_back(Vz);
    // T_g = (m/3)⟨|v − V|²⟩ with V the window-averaged bin velocity = (⟨|v|²⟩ − |V|²)/3.
    const double T = (b.v2 * inv - (Vx * Vx + Vy * Vy + Vz * Vz)) / 3.0;
    c.temperature.push_back(T);
    c.temperature_literal.push_back(2.0 * T);  // the paper's printed (2/3)⟨|v − V|²⟩ (§6.5)
    c.rotational_temperature.push_back(b.Iw2 * inv / 3.0);
  }
  return c;
}

void write_profile_group(const io::H5Group& file, const char* name, const ProfileColumns& c, const char* zname, const std::string& frame) {
  const io::H5Group g = file.group(name);
  g.attr("frame", frame);
  const hsize_t n = c.z.size();
  g.dataset(zname, c.z, {n}, "d", "bin centre (" + frame + ")");
  g.dataset((std::string(zname) + "_lower").c_str(), c.z_lower, {n}, "d", "lower bin edge");
  g.dataset("count", c.count, {n}, "particles", "mean number of particle centres in the bin per sample");
  g.dataset("number_density", c.number_density, {n}, "d^-3", "particle centres per volume, time-averaged");
  g.dataset("packing_fraction", c.packing_fraction, {n}, "1", "exact sphere-slab volume fraction, time-averaged");
  g.dataset("velocity_x", c.vx, {n}, "d/t_g", "mean velocity, window average per bin");
  g.dataset("velocity_y", c.vy, {n}, "d/t_g", "mean velocity, window average per bin");
  g.dataset("velocity_z", c.vz, {n}, "d/t_g", "mean velocity, window average per bin (floor frame: relative to the floor)");
  g.dataset("temperature", c.temperature, {n}, "m d^2/t_g^2", "translational granular temperature (m/3)<|v - V|^2> (physics.md 6.5)");
  g.dataset("temperature_literal", c.temperature_literal, {n}, "m d^2/t_g^2", "the paper's printed formula (2/3)<|v - V|^2>");
  g.dataset("rotational_temperature", c.rotational_temperature, {n}, "m d^2/t_g^2", "I <|w|^2>/3");
}

std::string csv(const ProfileColumns& c, const char* zname, bool full) {
  std::ostringstream os;
  os.precision(10);
  os << zname << ",count,number_density";
  if (full) os << ",packing_fraction,velocity_x,velocity_y,velocity_z,temperature,temperature_literal,rotational_temperature";
  os << '\n';
  for (std::size_t k = 0; k < c.z.size(); ++k) {
    os << c.z[k] << ',' << c.count[k] << ',' << c.number_density[k];
    if (full)
      os << ',' << c.packing_fraction[k] << ',' << c.vx[k] << ',' << c.vy[k] << ',' << c.vz[k] << ',' << c.temperature[k]
         << ',' << c.temperature_literal[k] << ',' << c.rotational_temperature[k];
    os << '\n';
  }
  return os.str();
}

}  // namespace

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
  // The sphere's share of bins k1..k2 as differences of F at the bins' edges (slab.hpp): one
  // division-free cubic per inner edge; the outer edges lie beyond the sphere, F(∓a).
  double below = sphere_volume_below(-kRadius);
  for (std::int64_t m = k1; m <= k2; ++m) {
    const double above = m == k2 ? sphere_volume_below(kRadius) : sphere_volume_below(origin_ + static_cast<double>(m + 1) * bin_ - z);
    bins_[static_cast<std::size_t>(m - first_)].volume += std::max(0.0, above - below);
    below = above;
  }
}

namespace {
constexpr io::Member<ProfileBin, double> kProfileBinMembers[] = {
    {".count", &ProfileBin::count}, {".volume", &ProfileBin::volume}, {".vx", &ProfileBin::vx}, {".vy", &ProfileBin::vy},
    {".vz", &ProfileBin::vz},       {".v2", &ProfileBin::v2},         {".Iw2", &ProfileBin::Iw2}};
}  // namespace

void Profile::save(io::SectionWriter& w, const std::string& name) const {
  w.put(name + ".bin", bin_), w.put(name + ".origin", origin_), w.put(name + ".first", first_);
  io::put_records(w, name, bins_, kProfileBinMembers);
}

void Profile::restore(const io::SectionReader& r, const std::string& name, const RestoreContext& c) {
  const double bin = bin_, origin = origin_;
  r.get(name + ".bin", bin_), r.get(name + ".origin", origin_), r.get(name + ".first", first_);
  bins_ = io::get_records(r, name, kProfileBinMembers);
  // A checkpoint's profile must be the one this config builds (issue #12.7: forged state).
  if (bins_.size() > (std::size_t{1} << 20) || bin_ != bin || origin_ != origin || first_ < -(std::int64_t{1} << 40) ||
      first_ > (std::int64_t{1} << 40))
    throw std::runtime_error("checkpoint state is inconsistent: a profile's binning differs from the config's");
  for (const ProfileBin& b : bins_) {
    c.check_sums("a profile's sums", b.count, {b.vx, b.vy, b.vz}, {b.v2}, {b.Iw2});
    c.check_sums("a profile's volumes", b.volume, {}, {});
  }
}

ProfilesObserver::ProfilesObserver(const Params& p)
    : inertia_(moment_of_inertia(p)), area_(p.box.lx * p.box.ly) {
  const double A = p.drive.shape == DriveShape::none ? 0.0 : p.drive.amplitude;
  // Lab bins start at the lowest floor position; floor-frame bins at the floor.
  lab_ = Profile(p.output.profile_bin, -A);
  floor_ = Profile(p.output.profile_bin, 0.0);
  centred_ = Profile(p.output.profile_bin, 0.0);
}

void ProfilesObserver::sample(const SampleView& s) {
  ++samples_;
  for (std::size_t i = 0; i < s.r.size(); ++i) {
    const Vec3 &r = s.r[i], &v = s.v[i];
    const double Iw2 = inertia_ * norm2(s.w[i]);
    lab_.add(r.z, v.x, v.y, v.z, Iw2, true);
    floor_.add(r.z - s.wall.z, v.x, v.y, v.z - s.wall.v, Iw2, true);
    centred_.add(r.z - s.z_cm, v.x, v.y, v.z, Iw2, false);
  }
}

void ProfilesObserver::save(io::SectionWriter& w) const {
  w.put("profiles.samples", samples_);
  lab_.save(w, "profiles.lab"), floor_.save(w, "profiles.floor"), centred_.save(w, "profiles.centred");
}

void ProfilesObserver::restore(const io::SectionReader& r, const RestoreContext& c) {
  r.get("profiles.samples", samples_);
  if (samples_ < 0 || static_cast<std::size_t>(samples_) != c.samples)
    throw std::runtime_error("checkpoint state is inconsistent: the profiles' sample count differs from the series'");
  lab_.restore(r, "profiles.lab", c), floor_.restore(r, "profiles.floor", c), centred_.restore(r, "profiles.centred", c);
}

void ProfilesObserver::write(const io::H5Group& file) const {
  const double samples = mean_over();
  const io::H5Group g = file.group("profiles");
  g.attr("samples", samples);
  g.attr("bin", lab_.bin());
  write_profile_group(g, "lab", columns(lab_, samples, area_), "z", "lab frame");
  write_profile_group(g, "floor", columns(floor_, samples, area_), "z", "floor frame, z - z_w(t)");
  write_profile_group(g, "centred", columns(centred_, samples, area_), "zeta", "centred, z - z_cm(t)");
}

std::string ProfilesObserver::csv_lab() const { return csv(columns(lab_, mean_over(), area_), "z", true); }
std::string ProfilesObserver::csv_floor() const { return csv(columns(floor_, mean_over(), area_), "z", true); }
std::string ProfilesObserver::csv_centred() const { return csv(columns(centred_, mean_over(), area_), "zeta", false); }

}  // namespace lfo::sim::observe
