#include "lfo/sim/predict.hpp"

namespace lfo::sim {

SineFloorResult predict_floor_sine(const Drive& drive, double t0, double z, double vz, double radius, double g,
                                   double horizon) {
  // physics.md §3.4. Gap and its rate at τ; M bounds |h''|.
  const double M = g + drive.amplitude() * drive.omega() * drive.omega();
  constexpr double kEpsLen = 1e-12;  // physics.md §3.7
  constexpr int kMaxIter = 10000;
  SineFloorResult res;
  double tau = 0.0;
  for (int it = 0; it < kMaxIter; ++it) {
    res.iterations = it + 1;
    const WallState w = drive.at(t0 + tau);
    const double h = z + tau * (vz - 0.5 * g * tau) - radius - w.z;
    const double dh = vz - g * tau - w.v;
    if (h <= kEpsLen && dh < 0.0) {
      res.tau = tau;
      return res;
    }
    // First root of the lower bound h + dh δ − (M/2) δ² (stable forms of §3.1, f2 = −M).
    const double delta = next_event_quadratic(h, dh, -M);
    // The bound is concave, so delta is finite; a vanishing step with h > eps would mean a
    // grazing, non-transversal approach: step on (h' ≥ 0 there, no impact).
    tau += std::fmax(delta, kEpsLen / (std::fabs(dh) + M * 1e-6 + 1e-300));
    if (tau > horizon) return res;
  }
  return res;  // grazing without impact for kMaxIter steps: no event before the horizon
}

}  // namespace lfo::sim
