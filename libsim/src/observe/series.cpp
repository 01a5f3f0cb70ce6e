#include "lfo/sim/observe/series.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <stdexcept>

#include "lfo/sim/io/h5_write.hpp"

namespace lfo::sim::observe {

SeriesObserver::SeriesObserver(const Params& p)
    : max_samples_(p.derived.samples),
      t_first_(p.derived.transient),
      dt_(p.derived.sample_interval),
      wall_reach_(p.drive.shape == DriveShape::none ? 0.0 : p.drive.amplitude),
      z_top_(grid_height_cap(p)),
      n_(static_cast<std::int32_t>(std::min<std::int64_t>(p.derived.n, std::numeric_limits<std::int32_t>::max()))),
      g_free_(p.output.g_free) {
  const auto k = static_cast<std::size_t>(p.derived.samples);
  time_.reserve(k), zcm_.reserve(k), wall_.reserve(k), n_below_.reserve(k);
}

void SeriesObserver::sample(const SampleView& s) {
  time_.push_back(s.t);
  zcm_.push_back(s.z_cm);
  wall_.push_back(s.wall.z);
  if (s.strobe) strobe_.push_back(static_cast<std::int64_t>(time_.size()) - 1);
  heights_.clear();
  std::int32_t below = 0;
  for (const Vec3& r : s.r) {
    if (r.z < s.z_cm) ++below;
    else if (r.z > s.z_cm) heights_.push_back(r.z);
  }
  n_below_.push_back(below);
  count_solid(s.z_cm);
}

void SeriesObserver::count_solid_sorted(double z_cm) {
  // n_solid by definition: the heights above z_cm in order, counted up to the first step > gap.
  std::sort(heights_.begin(), heights_.end());
  for (double gap : g_free_) {
    double prev = z_cm;
    std::int32_t solid = 0;
    for (double h : heights_) {
      if (h - prev > gap) break;
      prev = h;
      ++solid;
    }
    n_solid_.push_back(solid);
  }
}

void SeriesObserver::count_solid(double z_cm) {
  // The same counts without the sort (which was most of the series' cost in the observed column):
  // the heights go into buckets of the smallest gap's width, by a monotone index, so every
  // bucket's heights lie below the next one's. Where a bucket spans at most the smallest gap
  // (hi − lo ≤ g, exact: rounding is monotone, so no step inside it exceeds hi − lo), no chain
  // breaks inside it, and the sorted scan's steps that can break are those between consecutive
  // non-empty buckets, lo − (the previous bucket's hi): checked exactly as the scan checks them.
  // A bucket wider than g (rounding at its edge) or too many buckets: the sorted scan.
  if (g_free_.empty()) return;
  if (heights_.empty()) {
    n_solid_.insert(n_solid_.end(), g_free_.size(), 0);
    return;
  }
  const double g = *std::min_element(g_free_.begin(), g_free_.end()), inv = 1.0 / g;
  const double top = *std::max_element(heights_.begin(), heights_.end());
  const double span = (top - z_cm) * inv;
  if (!(span < static_cast<double>(4 * heights_.size() + 64))) return count_solid_sorted(z_cm);
  const auto nb = static_cast<std::size_t>(span) + 1;
  buckets_.assign(nb, Bucket{std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity(), 0});
  for (double h : heights_) {
    Bucket& b = buckets_[std::min(static_cast<std::size_t>((h - z_cm) * inv), nb - 1)];
    b.lo = std::min(b.lo, h), b.hi = std::max(b.hi, h), ++b.count;
  }
  for (const Bucket& b : buckets_)
    if (b.count > 0 && !(b.hi - b.lo <= g)) return count_solid_sorted(z_cm);
  for (double gap : g_free_) {
    double prev = z_cm;
    std::int32_t solid = 0;
    for (const Bucket& b : buckets_) {
      if (b.count == 0) continue;
      if (b.lo - prev > gap) break;
      solid += b.count;
      prev = b.hi;
    }
    n_solid_.push_back(solid);
  }
}

void SeriesObserver::save(io::SectionWriter& w) const {
  w.put("series.time", time_), w.put("series.z_cm", zcm_), w.put("series.wall_z", wall_);
  w.put("series.n_below", n_below_), w.put("series.n_solid", n_solid_), w.put("series.g_free", g_free_);
  w.put("series.stroboscopic_index", strobe_);
}

void SeriesObserver::restore(const io::SectionReader& r, const RestoreContext&) {
  const std::vector<double> g_free = g_free_;
  r.get("series.time", time_), r.get("series.z_cm", zcm_), r.get("series.wall_z", wall_);
  r.get("series.n_below", n_below_), r.get("series.n_solid", n_solid_), r.get("series.g_free", g_free_);
  r.get("series.stroboscopic_index", strobe_);
  const std::size_t K = time_.size();
  bool ok = zcm_.size() == K && wall_.size() == K && n_below_.size() == K && n_solid_.size() == K * g_free_.size() &&
            g_free_ == g_free && K <= static_cast<std::size_t>(max_samples_) && strobe_.size() <= K;
  for (std::int64_t s : strobe_) ok = ok && s >= 0 && static_cast<std::size_t>(s) < K;
  if (!ok) throw std::runtime_error("checkpoint state is inconsistent: the recorded series do not fit the config");
  // Every value is one the run could have recorded (issue #25 item 3: a forged n_below = −1 was
  // fitted as ρ_g without a word): sample k at t_first + k dt (as the engine times it, to
  // round-off), z_cm between the floor's lowest point and the grid's cap, the floor within its
  // stroke, counts within 0 … N.
  for (std::size_t k = 0; k < K; ++k) {
    const double t = t_first_ + static_cast<double>(k) * dt_;
    if (!(std::fabs(time_[k] - t) <= 1e-9 * (1.0 + std::fabs(t))))
      throw std::runtime_error("checkpoint state is inconsistent: sample " + std::to_string(k) + " is not at its time");
    if (!(zcm_[k] >= -wall_reach_ && zcm_[k] < z_top_) || !(std::fabs(wall_[k]) <= wall_reach_ * (1.0 + 1e-12)) || n_below_[k] < 0 ||
        n_below_[k] > n_)
      throw std::runtime_error("checkpoint state is inconsistent: sample " + std::to_string(k) + "'s z_cm, wall or count is out of range");
  }
  for (std::int32_t m : n_solid_)
    if (m < 0 || m > n_) throw std::runtime_error("checkpoint state is inconsistent: a cluster count is out of range");
}

void SeriesObserver::write(const io::H5Group& file) const {
  const io::H5Group g = file.group("series");
  const hsize_t k = time_.size(), G = g_free_.size();
  g.dataset("time", time_, {k}, "t_g", "sample times (after the transient)");
  g.dataset("z_cm", zcm_, {k}, "d", "centre of mass height, lab frame (mean floor at z = 0)");
  g.dataset("wall_z", wall_, {k}, "d", "floor position z_w(t)");
  g.dataset("n_below", n_below_, {k}, "particles", "particles with z < z_cm (for rho_g, physics.md 6.6)");
  g.dataset("n_solid", n_solid_, {k, G}, "particles", "particles with z_cm < z <= cluster top, one column per g_free (for m_s, physics.md 6.6)");
  g.dataset("g_free", g_free_, {G}, "d", "free-flight gap criteria of the n_solid columns");
  std::vector<double> st, sz;
  for (std::int64_t i : strobe_) st.push_back(time_[static_cast<std::size_t>(i)]), sz.push_back(zcm_[static_cast<std::size_t>(i)]);
  g.dataset("stroboscopic_index", strobe_, {strobe_.size()}, "1", "sample indices at t = (n + 1/4) T");
  g.dataset("stroboscopic_time", st, {st.size()}, "t_g", "times at the wall's maximum");
  g.dataset("stroboscopic_z_cm", sz, {sz.size()}, "d", "z_cm at the wall's maximum");
}

}  // namespace lfo::sim::observe
