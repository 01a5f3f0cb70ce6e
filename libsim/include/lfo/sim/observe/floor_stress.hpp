// The bottom stress σ_b(t) (physics.md §7.1): the floor's momentum transfer per base area and
// time over each sample interval, σ_b(t_k) = (I_k − I_{k−1})/(l_x l_y (t_k − t_{k−1})), k ≥ 1,
// with I the floor's cumulative vertical impulse on the particles (its collisions and the resting
// guard; the engine's Statistics::floor_impulse). The paper's model writes it as
// g ρ_g S cos 2ωt; its window mean is the weight per area N g/(l_x l_y) up to the column's
// momentum change. The side walls' share (friction with the moving box) is kept beside it.
// run.h5: /series/floor_impulse, /series/floor_stress, /series/side_wall_stress [m/(d t_g²)].
#pragma once

#include <vector>

#include "lfo/sim/observe/observer.hpp"

namespace lfo::sim::observe {

class FloorStressObserver final : public Observer {
 public:
  explicit FloorStressObserver(const Params& p) : area_(p.box.lx * p.box.ly) {}
  void sample(const SampleView& s) override;
  void save(io::SectionWriter& w) const override;
  void restore(const io::SectionReader& r, const RestoreContext& c) override;
  void write(const io::H5Group& file) const override;

  /// Cumulative vertical impulse of the floor and of the side walls at each sample [m d/t_g].
  const std::vector<double>& floor_impulse() const { return floor_imp_; }
  const std::vector<double>& side_impulse() const { return side_imp_; }
  /// σ_b over (t_{k−1}, t_k], k = 1 … K−1 [m/(d t_g²)].
  const std::vector<double>& floor_stress() const { return floor_stress_; }
  const std::vector<double>& side_wall_stress() const { return side_stress_; }

 private:
  void push_stress(double dt);  ///< σ over the latest interval without one, of length dt
  double area_;
  double t_prev_ = 0.0;
  std::vector<double> floor_imp_, side_imp_, floor_stress_, side_stress_;
};

}  // namespace lfo::sim::observe
