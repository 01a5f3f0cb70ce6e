#include "lfo/sim/drive.hpp"

#include <numbers>

namespace lfo::sim {

Drive::Drive(DriveShape shape, double amplitude, double omega) : shape_(shape), A_(amplitude), omega_(omega) {
  if (shape_ == DriveShape::none || !(omega_ > 0.0)) {
    shape_ = DriveShape::none;
    A_ = 0.0;
    return;
  }
  period_ = 2.0 * std::numbers::pi / omega_;
  half_ = 0.5 * period_;
  v0_ = 8.0 * A_ / period_;                 // physics.md §2.1
  alpha_ = 32.0 * A_ / (period_ * period_);  // physics.md §2.1
}

std::int64_t Drive::segment_index(double t) const {
  if (!moving()) return 0;
  return static_cast<std::int64_t>(std::floor(t / half_));
}

WallState Drive::at(double t) const {
  if (!moving()) return {};
  const std::int64_t k = segment_index(t);
  return in_segment(k, t - segment_start(k));
}

double Drive::max_acceleration() const {
  switch (shape_) {
    case DriveShape::biparabolic: return alpha_;
    case DriveShape::sine: return A_ * omega_ * omega_;
    case DriveShape::none: break;
  }
  return 0.0;
}

double Drive::max_speed() const {
  switch (shape_) {
    case DriveShape::biparabolic: return v0_;
    case DriveShape::sine: return A_ * omega_;
    case DriveShape::none: break;
  }
  return 0.0;
}

}  // namespace lfo::sim
