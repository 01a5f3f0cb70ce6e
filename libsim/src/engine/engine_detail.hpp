// Constants and small helpers shared by the engine's source files (libsim/src/engine/, and
// simulation.cpp, the event loop). Private to libsim.
#pragma once

#include <cstdint>

#include "lfo/sim/simulation.hpp"

namespace lfo::sim::engine_detail {

// Calendar slots: the two global events come before the particles' (slot i + kGlobalSlots).
inline constexpr std::uint32_t kSegmentSlot = 0;
inline constexpr std::uint32_t kSampleSlot = 1;
inline constexpr std::uint32_t kGlobalSlots = 2;
// A particle's last partner when it was not a particle (the re-collision guard, physics.md §3.1).
inline constexpr std::int32_t kFloorPartner = -2;
inline constexpr std::int32_t kWallPartner = -10;  // − face
inline constexpr std::uint8_t kFloorFace = 4;      // wall_normal's floor (collide.hpp)
inline constexpr std::uint64_t kZenoLimit = 10'000'000;  // events at one instant before we call it a Zeno loop

/// The minimum-image difference along an axis of length L (no change on a closed axis).
inline double min_image(double d, bool periodic, double L) {
  if (!periodic) return d;
  if (d > 0.5 * L) return d - L;
  if (d < -0.5 * L) return d + L;
  return d;
}

}  // namespace lfo::sim::engine_detail

namespace lfo::sim {
inline Vec3 Simulation::separation(const Vec3& a, const Vec3& b) const {
  using engine_detail::min_image;
  return {min_image(a.x - b.x, grid_.px, grid_.Lx), min_image(a.y - b.y, grid_.py, grid_.Ly), min_image(a.z - b.z, grid_.pz, grid_.Lz)};
}
}  // namespace lfo::sim
