// validation.md T0: the wall law (physics.md §2), exact values and continuity.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "lfo/sim/drive.hpp"

using namespace lfo::sim;

namespace {
constexpr double kTwoPi = 2.0 * std::numbers::pi;
// 1e-14 absolute: the table's values are O(1..32) and are exact in binary except for π's
// rounding in T = 2π/ω, which enters at ~1e-16 relative.
constexpr double kTol = 1e-14 * 32;
}  // namespace

TEST(DriveBiparabolic, TableT0) {
  const Drive d(DriveShape::biparabolic, 1.0, kTwoPi);  // A = 1, T = 1
  struct Row { double t, z, v, a; };
  for (const Row& r : {Row{0, 0, 8, -32}, Row{0.125, 0.75, 4, -32}, Row{0.25, 1, 0, -32}, Row{0.5, 0, -8, 32},
                       Row{0.625, -0.75, -4, 32}, Row{0.75, -1, 0, 32}}) {
    const WallState w = d.at(r.t);
    EXPECT_NEAR(w.z, r.z, kTol) << "t = " << r.t;
    EXPECT_NEAR(w.v, r.v, kTol) << "t = " << r.t;
    EXPECT_NEAR(w.a, r.a, kTol) << "t = " << r.t;
  }
  EXPECT_NEAR(d.v0(), 8.0, kTol);
  EXPECT_NEAR(d.alpha(), 32.0, kTol);
}

TEST(DriveSine, TableT0) {
  const Drive d(DriveShape::sine, 1.0, kTwoPi);
  EXPECT_NEAR(d.at(0.125).z, 0.7071067811865476, 1e-14);
  // The segment form σ_k A sin(ω s) equals A sin(ω t) across segments.
  for (double t : {0.3, 0.6, 0.9, 1.7, 12.34}) EXPECT_NEAR(d.at(t).z, std::sin(kTwoPi * t), 1e-12) << t;
}

TEST(DriveBiparabolic, ContinuousAtSegmentBoundariesWithIntegerCounter) {
  // z_w and v_w are continuous at t = k T/2 for k up to 1e7 (T0): the end of segment k−1
  // evaluated at local time T/2 meets the start of segment k. The residual is round-off of
  // s(v0 − αs/2) at s = T/2: a few ulps of v0 T/2 = 4.
  for (const Drive& d : {Drive(DriveShape::biparabolic, 1.0, kTwoPi), Drive(DriveShape::sine, 1.0, kTwoPi)}) {
    for (std::int64_t k : {1LL, 2LL, 3LL, 1000LL, 1000001LL, 9999999LL, 10000000LL}) {
      const WallState end = d.in_segment(k - 1, d.half_period());
      const WallState start = d.in_segment(k, 0.0);
      EXPECT_EQ(start.z, 0.0) << "every segment starts at z_w = 0 exactly";
      EXPECT_NEAR(end.z, start.z, 1e-14) << k;
      EXPECT_NEAR(end.v, start.v, 1e-13) << k;
    }
  }
}

TEST(DriveBiparabolic, SameAmplitudePeriodAndZeroCrossingsAsSine) {
  // physics.md §2.1: extrema ±A at T/4 and 3T/4, zeros at 0, T/2, T; C¹.
  const double A = 0.4, omega = 31.6;
  const Drive d(DriveShape::biparabolic, A, omega);
  const double T = d.period();
  EXPECT_NEAR(d.at(0.25 * T).z, A, 1e-14);
  EXPECT_NEAR(d.at(0.75 * T).z, -A, 1e-14);
  EXPECT_NEAR(d.at(0.25 * T).v, 0.0, 1e-12);
  EXPECT_NEAR(d.max_speed(), 4.0 / std::numbers::pi * A * omega, 1e-12);
  EXPECT_NEAR(d.max_acceleration(), 8.0 / (std::numbers::pi * std::numbers::pi) * A * omega * omega, 1e-10);
}

TEST(DriveNone, StandsStill) {
  const Drive d(DriveShape::none, 1.0, 3.0);
  EXPECT_FALSE(d.moving());
  EXPECT_EQ(d.at(12.0).z, 0.0);
  EXPECT_EQ(d.at(12.0).v, 0.0);
}
