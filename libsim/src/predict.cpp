#include "lfo/sim/predict.hpp"

#include <cmath>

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

RiderContact predict_rider_contact(const Drive& drive, double t0, const Vec3& ri, const Vec3& vi, double g, const Vec3& rider,
                                   double horizon, double eps_v) {
  const double M = g + drive.max_acceleration();
  constexpr double kSlack = 1e-12;  // the overlap a step may allow [d]
  constexpr double kTouch = 1e-10;  // a gap this small is a contact [d]
  constexpr int kMaxSteps = 64;
  RiderContact res;
  double tau = 0.0;
  for (int it = 0; it < kMaxSteps; ++it) {
    res.iterations = it + 1;
    const WallState w = drive.at(t0 + tau);
    const Vec3 r{ri.x + vi.x * tau - rider.x, ri.y + vi.y * tau - rider.y, ri.z + tau * (vi.z - 0.5 * g * tau) - (w.z + rider.z)};
    const Vec3 v{vi.x, vi.y, vi.z - g * tau - w.v};
    const double dist = norm(r), h = dist - 1.0, dh = dot(r, v) / dist;
    if (h <= kTouch) {
      if (dh < -eps_v) return res.tau = tau, res;
      // h'' = (|v|² − h'²)/|r| + r̂·a, a = −(g + a_w) ẑ.
      const double d2h = (norm2(v) - dh * dh) / dist - r.z / dist * (g + w.a);
      if (dh <= eps_v && d2h < 0.0) return res.tau = tau, res;
    }
    // The gap may fall to −kSlack within the step. From an overlap beyond that (left by earlier
    // contacts), a receding pair steps exactly until the bound returns to the present gap, so that
    // overlaps do not accumulate over a resting particle's many small bounces; a grazing one
    // (|h'| ≤ eps_v, h'' ≥ 0) by the step over which M alone would close kSlack.
    const double room = h + kSlack;
    double step;
    if (room > 0.0) {
      const double D = std::sqrt(dh * dh + 2.0 * M * room);
      step = dh >= 0.0 ? (dh + D) / M : 2.0 * room / (D - dh);
    } else {
      step = dh > eps_v ? 2.0 * dh / M : std::sqrt(2.0 * kSlack / M);
    }
    tau += step;
    if (tau >= horizon) return res;
  }
  res.tau = tau, res.exhausted = true;
  return res;
}

double rider_renewal_time(const Drive& drive, double t0, double h) {
  if (!drive.moving()) return kNever;
  const double M = drive.max_acceleration(), z0 = drive.at(t0).z;
  double tau = 0.0;
  for (int it = 0; it < 8; ++it) {
    const WallState w = drive.at(t0 + tau);
    const double room = h - std::fabs(w.z - z0);
    if (room <= 0.0) break;
    const double speed = std::fabs(w.v);
    const double step = 2.0 * room / (speed + std::sqrt(speed * speed + 2.0 * M * room));
    tau += step;
    if (step < 0.05 * tau) break;
  }
  return tau;
}

}  // namespace lfo::sim
