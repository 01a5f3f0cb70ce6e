#include "lfo/sim/observe/phase_observer.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "observe/slab.hpp"

namespace lfo::sim::observe {

PhaseObserver::PhaseObserver(const Params& p)
    : p_(p), inertia_(p.particles.inertia_factor * kRadius * kRadius), bin_(p.output.field_bin),
      window_(p.derived.phase_window), nx_(field_columns(p)),
      phi_bot_sum_(kPhaseBins, 0.0), phi_bot_n_(kPhaseBins, 0) {
  kinetic_.reserve(static_cast<std::size_t>(p.derived.samples));
}

void PhaseObserver::sample(const SampleView& s, bool strobe) {
  const std::size_t n = s.r.size();
  const double t = s.t;
  const WallState& w = s.wall;
  double kinetic = 0.0, slab = 0.0;
  // The window of this sample; a new one starts empty (rows grow with the particles' heights).
  const auto wk = static_cast<std::size_t>(std::max(0.0, std::floor((t - p_.derived.transient) / window_ * (1.0 + 1e-12))));
  if (wk >= windows_.size()) windows_.resize(wk + 1), window_n_.resize(wk + 1, 0);
  std::vector<FieldBin>& field = windows_[wk];
  ++window_n_[wk];
  if (strobe) column_z_.assign(static_cast<std::size_t>(nx_), {});
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3 &r = s.r[i], &v = s.v[i], &om = s.w[i];
    kinetic += 0.5 * norm2(v) + 0.5 * inertia_ * norm2(om);
    const double zf = r.z - w.z;  // floor frame
    slab += slab_volume(zf, kRadius, kRadius + 2.0);
    const auto ix = static_cast<std::size_t>(std::clamp(static_cast<std::int32_t>(std::floor(r.x / bin_)), 0, nx_ - 1));
    const auto iz = static_cast<std::size_t>(std::max(0.0, std::floor(zf / bin_)));
    const std::size_t idx = iz * static_cast<std::size_t>(nx_) + ix;
    if (idx >= field.size()) field.resize((iz + 1) * static_cast<std::size_t>(nx_));
    field[idx].add(v.x, v.y, v.z - w.v);
    if (strobe) column_z_[ix].push_back(zf);
  }
  kinetic_.push_back(kinetic);
  if (p_.derived.period > 0) {
    const double cycles = t / (2.0 * p_.derived.period);  // over two periods
    const int k = std::clamp(static_cast<int>(std::floor((cycles - std::floor(cycles)) * kPhaseBins + 1e-9)), 0, kPhaseBins - 1);
    phi_bot_sum_[static_cast<std::size_t>(k)] += slab / (p_.box.lx * p_.box.ly * 2.0);
    ++phi_bot_n_[static_cast<std::size_t>(k)];
  }
  if (strobe) {
    // h(x, n): the mean z' of the upper half (the larger ⌈n/2⌉ heights) of each x bin.
    for (auto& col : column_z_) {
      if (col.empty()) {
        bed_height_.push_back(std::numeric_limits<double>::quiet_NaN());
        continue;
      }
      const std::size_t half = col.size() / 2;
      std::nth_element(col.begin(), col.begin() + static_cast<std::ptrdiff_t>(half), col.end());
      double sum = 0.0;
      for (std::size_t k = half; k < col.size(); ++k) sum += col[k];
      bed_height_.push_back(sum / static_cast<double>(col.size() - half));
    }
  }
}

void PhaseObserver::save(io::BlobWriter& w) const {
  w.put(phi_bot_sum_);
  w.put(phi_bot_n_);
  w.put(static_cast<std::uint64_t>(windows_.size()));
  for (const auto& f : windows_) w.put(f);
  w.put(window_n_);
  w.put(bed_height_);
  w.put(kinetic_);
}

void PhaseObserver::restore(io::BlobReader& r, std::size_t samples, std::size_t strobes) {
  r.get(phi_bot_sum_);
  r.get(phi_bot_n_);
  std::uint64_t nw = 0;
  r.get(nw);
  // At most one window per sample (a forged count must not allocate without bound).
  if (nw > samples + 1) throw std::runtime_error("checkpoint state is inconsistent: more phase windows than samples");
  windows_.assign(static_cast<std::size_t>(nw), {});
  for (auto& f : windows_) r.get(f);
  r.get(window_n_);
  r.get(bed_height_);
  r.get(kinetic_);
  bool ok = phi_bot_sum_.size() == kPhaseBins && phi_bot_n_.size() == kPhaseBins && window_n_.size() == windows_.size() &&
            kinetic_.size() == samples && bed_height_.size() == strobes * static_cast<std::size_t>(nx_);
  std::int64_t total = 0;
  for (std::size_t k = 0; ok && k < windows_.size(); ++k) {
    ok = windows_[k].size() % static_cast<std::size_t>(nx_) == 0 && window_n_[k] >= 0;
    total += window_n_[k];
  }
  for (std::int64_t c : phi_bot_n_) ok = ok && c >= 0;
  ok = ok && static_cast<std::size_t>(total) == samples;
  if (!ok) throw std::runtime_error("checkpoint state is inconsistent: the phase observer's sums do not fit the config");
}

}  // namespace lfo::sim::observe
