#include "lfo/sim/observe/floor_stress.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "lfo/sim/io/h5_write.hpp"
#include "lfo/sim/simulation.hpp"

namespace lfo::sim::observe {

void FloorStressObserver::sample(const SampleView& s) {
  floor_imp_.push_back(s.engine.floor_impulse);
  side_imp_.push_back(s.engine.side_impulse);
  if (floor_imp_.size() > 1) push_stress(s.t - t_prev_);
  t_prev_ = s.t;
}

void FloorStressObserver::push_stress(double dt) {
  const std::size_t k = floor_stress_.size() + 1;
  floor_stress_.push_back((floor_imp_[k] - floor_imp_[k - 1]) / (area_ * dt));
  side_stress_.push_back((side_imp_[k] - side_imp_[k - 1]) / (area_ * dt));
}

void FloorStressObserver::save(io::SectionWriter& w) const {
  // The stresses follow from the impulses and the sample times: only the impulses are saved.
  w.put("floor_stress.floor_impulse", floor_imp_), w.put("floor_stress.side_impulse", side_imp_);
}

void FloorStressObserver::restore(const io::SectionReader& r, const RestoreContext& c) {
  r.get("floor_stress.floor_impulse", floor_imp_), r.get("floor_stress.side_impulse", side_imp_);
  const auto finite = [](const std::vector<double>& v) { return std::all_of(v.begin(), v.end(), [](double x) { return std::isfinite(x); }); };
  if (floor_imp_.size() != c.samples || side_imp_.size() != c.samples || !c.time || c.time->size() != c.samples || !finite(floor_imp_) ||
      !finite(side_imp_))
    throw std::runtime_error("checkpoint state is inconsistent: the floor-stress series do not fit the samples");
  floor_stress_.clear(), side_stress_.clear();
  const std::vector<double>& t = *c.time;
  for (std::size_t k = 1; k < t.size(); ++k) push_stress(t[k] - t[k - 1]);  // as sample() computed them
  t_prev_ = t.empty() ? 0.0 : t.back();
}

void FloorStressObserver::write(const io::H5Group& file) const {
  const io::H5Group g = file.group("series");
  const hsize_t k = floor_imp_.size(), k1 = floor_stress_.size();
  g.dataset("floor_impulse", floor_imp_, {k}, "m d/t_g", "vertical momentum given by the floor since t = 0");
  g.dataset("floor_stress", floor_stress_, {k1}, "m/(d t_g^2)",
            "sigma_b: floor impulse per base area per time over (t_{k-1}, t_k], k = 1 ... K-1 (physics.md 7.1)");
  g.dataset("side_wall_stress", side_stress_, {k1}, "m/(d t_g^2)",
            "vertical impulse of the side walls (friction) per base area per time over (t_{k-1}, t_k]");
}

}  // namespace lfo::sim::observe
