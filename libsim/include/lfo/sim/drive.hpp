// Vertical motion of the whole box (floor and side walls): physics.md §2.
//
// Both laws are written per half-period segment k, covering [k T/2, (k+1) T/2), with
// sign σ_k = +1 for even k and −1 for odd k, and local time s = t − k T/2 ∈ [0, T/2):
//   bi-parabolic (§2.1) [DERIVED; convention PROPOSAL]:
//     z_w = σ_k (v0 s − α s²/2),  v_w = σ_k (v0 − α s),  a_w = −σ_k α,  v0 = 8A/T, α = 32A/T²
//   sine (§2.2) [PAPER test runs]:
//     z_w = σ_k A sin(ω s),  v_w = σ_k A ω cos(ω s),  a_w = −σ_k A ω² sin(ω s)
// At every segment start z_w = 0 exactly. The engine keeps k as an integer counter, so the
// phase stays exact over any number of periods (no fmod of a large t).
// Lab frame; z = 0 is the mean floor position; times in t_g.
#pragma once

#include <cmath>
#include <cstdint>

#include "lfo/sim/params.hpp"

namespace lfo::sim {

struct WallState {
  double z = 0.0;  ///< wall (floor) position z_w [d]
  double v = 0.0;  ///< wall velocity v_w [d/t_g]
  double a = 0.0;  ///< wall acceleration a_w [d/t_g²] (right limit at segment starts)
};

class Drive {
 public:
  Drive() = default;
  Drive(DriveShape shape, double amplitude, double omega);

  DriveShape shape() const { return shape_; }
  double amplitude() const { return A_; }
  double omega() const { return omega_; }
  double period() const { return period_; }
  double half_period() const { return half_; }
  double v0() const { return v0_; }
  double alpha() const { return alpha_; }
  bool moving() const { return shape_ != DriveShape::none; }

  /// Start time k T/2 of segment k.
  double segment_start(std::int64_t k) const { return static_cast<double>(k) * half_; }
  /// Segment containing t (t ≥ 0), for callers without a counter of their own.
  std::int64_t segment_index(double t) const;

  /// Wall state at local time s ∈ [0, T/2] of segment k.
  WallState in_segment(std::int64_t k, double s) const {
    const double sigma = (k & 1) ? -1.0 : 1.0;
    switch (shape_) {
      case DriveShape::biparabolic:
        return {sigma * s * (v0_ - 0.5 * alpha_ * s), sigma * (v0_ - alpha_ * s), -sigma * alpha_};
      case DriveShape::sine: {
        const double ph = omega_ * s;
        const double sn = std::sin(ph), cs = std::cos(ph);
        return {sigma * A_ * sn, sigma * A_ * omega_ * cs, -sigma * A_ * omega_ * omega_ * sn};
      }
      case DriveShape::none:
        break;
    }
    return {};
  }
  /// Wall state at absolute time t.
  WallState at(double t) const;

  /// Largest |a_w| over a period: α (bi-parabolic) or A ω² (sine).
  double max_acceleration() const;
  /// Largest |v_w| over a period: v0 (bi-parabolic) or A ω (sine).
  double max_speed() const;

 private:
  DriveShape shape_ = DriveShape::none;
  double A_ = 0.0, omega_ = 0.0, period_ = 0.0, half_ = 0.0, v0_ = 0.0, alpha_ = 0.0;
};

}  // namespace lfo::sim
