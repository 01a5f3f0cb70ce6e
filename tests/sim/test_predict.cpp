// validation.md T1: event times (physics.md §3), exact values from calc/events.py.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "lfo/sim/predict.hpp"

using namespace lfo::sim;

namespace {
constexpr double kRel = 1e-12;  // T1 tolerance: 1e-12 relative (closed forms in double precision)
constexpr double kTwoPi = 2.0 * std::numbers::pi;
}  // namespace

TEST(PredictPair, E1HeadOnWithOffset) {
  // r1 = 0, r2 = (3, 0.5, 0), v1 = (1,0,0), v2 = (−1,0,0), σ = 1 → τ = (6 − √3)/4.
  const double tau = predict_pair(Vec3{-3, -0.5, 0}, Vec3{2, 0, 0});
  EXPECT_NEAR(tau, 1.0669872981077808, kRel * 1.07);
  EXPECT_NEAR(tau, (6.0 - std::sqrt(3.0)) / 4.0, kRel * 1.07);
}

TEST(PredictPair, E5OverlapApproachingIsImmediateRecedingIsNone) {
  // Bannerman et al. 2014: an overlapped, approaching pair collides now; receding: no event.
  EXPECT_EQ(predict_pair(Vec3{0.999999, 0, 0}, Vec3{-1, 0, 0}), 0.0);
  EXPECT_EQ(predict_pair(Vec3{0.999999, 0, 0}, Vec3{1, 0, 0}), kNever);
  EXPECT_EQ(predict_pair(Vec3{3, 0, 0}, Vec3{0, 1, 0}), kNever) << "moving apart sideways";
  EXPECT_EQ(predict_pair(Vec3{3, 2, 0}, Vec3{-1, 0, 0}), kNever) << "a miss (disc < 0)";
}

TEST(PredictQuadratic, E5FarRootAfterABounce) {
  // f0 = 0, f1 = +2, f2 = −1 (just bounced off the floor): the far root τ = 4, not 0.
  EXPECT_DOUBLE_EQ(next_event_quadratic(0.0, 2.0, -1.0), 4.0);
  // Overlapped and receding with f2 < 0 comes back: the far root.
  EXPECT_GT(next_event_quadratic(-1e-12, 1.0, -1.0), 1.9);
  // Linear: approaching from 3 at speed 2 → 1.5; receding → none.
  EXPECT_DOUBLE_EQ(next_event_quadratic(3.0, -2.0, 0.0), 1.5);
  EXPECT_EQ(next_event_quadratic(3.0, 2.0, 0.0), kNever);
  // Convex and approaching but never touching (D < 0) → none.
  EXPECT_EQ(next_event_quadratic(1.0, -1.0, 4.0), kNever);
}

TEST(PredictFloor, E2BiparabolicSegmentSearch) {
  // A = 1, T = 1; particle at rest at z = 3.5 at t = 0; no root in segments 0–3, contact in
  // segment 4 at t = 2.123728580549388 (calc/events.py).
  const Drive d(DriveShape::biparabolic, 1.0, kTwoPi);
  const double g = 1.0, a = 0.5;
  double t_contact = kNever;
  std::int64_t seg = -1;
  for (std::int64_t k = 0; k < 20 && t_contact == kNever; ++k) {
    const double t0 = d.segment_start(k);
    const WallState w = d.in_segment(k, 0.0);
    const double zp = 3.5 - 0.5 * g * t0 * t0, vp = -g * t0;
    const double tau = predict_floor_parabolic(zp - a - w.z, vp - w.v, -g - w.a, d.half_period());
    if (tau != kNever) t_contact = t0 + tau, seg = k;
  }
  EXPECT_EQ(seg, 4);
  EXPECT_NEAR(t_contact, 2.123728580549388, kRel * 2.2);
  const WallState w = d.at(t_contact);
  EXPECT_NEAR(w.v, 4.040685422419585, 1e-11);  // dv_w/dt = α = 32: 1e-12 in t → 3e-11 in v at most
}

TEST(PredictFloor, E3SineConservativeAdvancement) {
  const Drive d(DriveShape::sine, 1.0, kTwoPi);
  const SineFloorResult r = predict_floor_sine(d, 0.0, 3.5, 0.0, 0.5, 1.0, 10.0);
  EXPECT_NEAR(r.tau, 2.1304017355398566, 1e-10);  // T1: 1e-10 for the iterative search
  EXPECT_NEAR(d.at(r.tau).v, 4.2895612706, 1e-9);
  EXPECT_LT(r.iterations, 200);
  // Right after a bounce (gap 0, moving up faster than the wall) the same root is not found again.
  const WallState w = d.at(r.tau);
  const SineFloorResult again = predict_floor_sine(d, r.tau, w.z + 0.5, w.v + 5.0, 0.5, 1.0, 10.0);
  EXPECT_GT(again.tau, 0.1);
  // Horizon: no contact within it → kNever.
  EXPECT_EQ(predict_floor_sine(d, 0.0, 3.5, 0.0, 0.5, 1.0, 1.0).tau, kNever);
}

TEST(PredictCell, E4CrossingWithGravity) {
  // Cell [0,1) in z, z = 0.3, g = 1 (calc/events.py).
  ZCrossing c = predict_z_faces(0.3, 1.2, 0.0, 1.0, 1.0);
  EXPECT_TRUE(c.up);
  EXPECT_NEAR(c.tau, 1.0, kRel);
  c = predict_z_faces(0.3, 1.1, 0.0, 1.0, 1.0);
  EXPECT_FALSE(c.up);
  EXPECT_NEAR(c.tau, 2.445362404707371, kRel * 2.5);
  c = predict_z_faces(0.3, -0.5, 0.0, 1.0, 1.0);
  EXPECT_FALSE(c.up);
  EXPECT_NEAR(c.tau, 0.4219544457292887, kRel);
  // Bottom row of an open box: no lower face.
  EXPECT_EQ(predict_z_faces(0.3, -0.5, 0.0, 1.0, 1.0, false).tau, kNever);
  // Without gravity (periodic bulk): linear.
  EXPECT_NEAR(predict_z_faces(0.3, 0.7, 0.0, 1.0, 0.0).tau, 1.0, kRel);
  EXPECT_NEAR(predict_z_faces(0.3, -0.6, 0.0, 1.0, 0.0).tau, 0.5, kRel);
}

TEST(PredictLinear, SideWall) {
  // x = 2 moving at −0.5 towards the wall x = a: gap 1.5 → τ = 3.
  EXPECT_DOUBLE_EQ(predict_linear(2.0 - 0.5, -0.5), 3.0);
  EXPECT_EQ(predict_linear(1.5, 0.5), kNever);
  EXPECT_EQ(predict_linear(-1e-15, -0.5), 0.0) << "overlapped and approaching: now";
}
