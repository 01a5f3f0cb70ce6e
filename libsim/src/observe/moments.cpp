#include "lfo/sim/observe/moments.hpp"

#include <cmath>
#include <stdexcept>

#include "lfo/sim/simulation.hpp"

namespace lfo::sim::observe {

void MomentsObserver::sample(const SampleView& s) {
  if (samples_ == 0) pairs0_ = s.engine.pair_collisions, virial0_ = s.engine.virial;
  double v2 = 0.0, w2 = 0.0;
  for (std::size_t i = 0; i < s.r.size(); ++i) v2 += norm2(s.v[i]), w2 += inertia_ * norm2(s.w[i]);
  ++samples_;
  sum_v2_ += v2;
  sum_Iw2_ += w2;
  const double delta = s.z_cm - zcm_mean_;
  zcm_mean_ += delta / static_cast<double>(samples_);
  zcm_m2_ += delta * (s.z_cm - zcm_mean_);
}

void MomentsObserver::save(io::SectionWriter& w) const {
  w.put("moments.samples", samples_), w.put("moments.sum_v2", sum_v2_), w.put("moments.sum_Iw2", sum_Iw2_);
  w.put("moments.z_cm_mean", zcm_mean_), w.put("moments.z_cm_m2", zcm_m2_);
  w.put("moments.pair_collisions_at_start", pairs0_), w.put("moments.virial_at_start", virial0_);
}

void MomentsObserver::restore(const io::SectionReader& r, const RestoreContext& c) {
  r.get("moments.samples", samples_), r.get("moments.sum_v2", sum_v2_), r.get("moments.sum_Iw2", sum_Iw2_);
  r.get("moments.z_cm_mean", zcm_mean_), r.get("moments.z_cm_m2", zcm_m2_);
  r.get("moments.pair_collisions_at_start", pairs0_), r.get("moments.virial_at_start", virial0_);
  const double n = static_cast<double>(c.particles) * static_cast<double>(samples_);
  if (samples_ != c.samples || pairs0_ > (std::uint64_t{1} << 53) ||
      !(sum_v2_ >= 0 && sum_v2_ <= n * c.speed * c.speed * (1 + 1e-9) && std::isfinite(sum_Iw2_) && sum_Iw2_ >= 0 && std::isfinite(zcm_m2_) &&
        zcm_m2_ >= 0 && std::isfinite(zcm_mean_) && std::isfinite(virial0_)))
    throw std::runtime_error("checkpoint state is inconsistent: the summary moments do not fit the series");
}

}  // namespace lfo::sim::observe
