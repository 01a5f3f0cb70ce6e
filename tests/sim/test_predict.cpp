// validation.md T1: event times (physics.md §3), exact values from calc/events.py.
#include <gtest/gtest.h>

#include <algorithm>

#include <cmath>
#include <numbers>
#include <random>
#include <vector>

#include "../../libsim/src/pair_kernel.hpp"  // internal to libsim: tested directly
#include "lfo/sim/kinematics.hpp"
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

// The pair kernels of a prediction (libsim/src/pair_kernel.hpp): the 4-wide AVX kernel must pick
// the scalar kernel's two neighbours with the same bits (the engine's results may not depend on the CPU
// it runs on), and both the ones predict_pair's times and the re-collision guard give.
TEST(PairKernel, AvxAndScalarPickTheSameEarliestTwoAsPredictPair) {
  // Both kernels against a reference built from predict_pair: the earliest and second-earliest
  // contact in (time, list position) order, after the re-collision guard. Exact equality, no
  // tolerance, by design (same operations, no FMA). Particles repeat in a list, so equal times —
  // the ties the position must break — occur in most lists.
  using namespace lfo::sim::detail;
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  constexpr std::uint32_t kParticles = 64, kStride = 8, kTouching = 5;
  const Vec3 ri{0.1, -0.2, 0.05}, vi{0.3, 0.4, -0.5};
  std::vector<double> records(kParticles * kStride);
  for (std::uint32_t j = 0; j < kParticles; ++j) {
    double* p = &records[j * kStride];
    p[0] = 1.5 * u(rng), p[1] = 1.5 * u(rng), p[2] = 1.5 * u(rng);  // within a list's reach of the origin
    p[3] = 0.01 * (u(rng) - 1.0);                                     // last event before now = 0
    p[4] = u(rng), p[5] = u(rng), p[6] = u(rng);
  }
  // Particle kTouching overlaps i (distance 0.9) and approaches it: contact time 0, the guard's case.
  double* touching = &records[kTouching * kStride];
  touching[0] = ri.x + 0.9, touching[1] = ri.y, touching[2] = ri.z, touching[3] = 0.0;
  touching[4] = vi.x - 0.5, touching[5] = vi.y, touching[6] = vi.z;
  // Images: the code of s = (sx, sy, sz) ∈ {−1, 0, 1}³ is (sx+1) + 3(sy+1) + 9(sz+1), l = 10.
  std::vector<double> images(4 * 27);
  for (int c = 0; c < 27; ++c) {
    images[4 * c] = 10.0 * (c % 3 - 1), images[4 * c + 1] = 10.0 * (c / 3 % 3 - 1), images[4 * c + 2] = 10.0 * (c / 9 - 1);
  }
  int ties = 0, guards = 0;
  for (const double g : {0.0, 1.0}) {
    for (const std::uint32_t last : {~0u, kTouching}) {
      for (std::uint32_t count = 1; count <= 23; ++count) {  // every tail length of a block of 4
        std::vector<std::uint32_t> list(count + 4);
        for (std::uint32_t k = 0; k < list.size(); ++k) {
          // Mostly the unshifted image (code 13), every fifth a random one (far, so mostly misses).
          const std::uint32_t code = k % 5 == 0 ? static_cast<std::uint32_t>(rng() % 27) : 13u;
          list[k] = static_cast<std::uint32_t>(rng() % kParticles) | code << 26;
        }
        if (count > 2) list[count / 2] = kTouching | 13u << 26;
        const PairLoop loop{records.data(), kStride, list.data(), count, 26, images.data(), 0.0, g, ri, vi, last, 1e3};
        // The reference: every contact time, then the two smallest (time, position) pairs.
        std::vector<std::pair<double, std::uint32_t>> times;
        std::uint32_t dropped = 0;
        for (std::uint32_t k = 0; k < count; ++k) {
          const std::uint32_t j = list[k] & ((1u << 26) - 1);
          const double* p = &records[j * kStride];
          const double* s = &images[4 * (list[k] >> 26)];
          const double tj = 0.0 - p[3];
          const Vec3 rj = flight_position(Vec3{p[0], p[1], p[2]}, Vec3{p[4], p[5], p[6]}, tj, g);
          const Vec3 rij{ri.x - rj.x - s[0], ri.y - rj.y - s[1], ri.z - rj.z - s[2]};
          const Vec3 vij = vi - flight_velocity(Vec3{p[4], p[5], p[6]}, tj, g);
          double tau = predict_pair(rij, vij);
          if (tau == 0.0 && j == last && dot(rij, vij) > -1e3) tau = kNever, ++dropped;
          times.emplace_back(tau, k);
        }
        std::sort(times.begin(), times.end());
        times.emplace_back(kNever, ~0u), times.emplace_back(kNever, ~0u);
        if (times[0].first < kNever && times[0].first == times[1].first) ++ties;
        guards += static_cast<int>(dropped);
        for (const PairBest& b : {pair_best_scalar(loop), pair_best_avx(loop)}) {
          EXPECT_EQ(b.t1, times[0].first) << "g = " << g << ", count " << count;
          EXPECT_EQ(b.t2, times[1].first) << "g = " << g << ", count " << count;
          EXPECT_EQ(b.k1, times[0].first < kNever ? times[0].second : ~0u);
          EXPECT_EQ(b.k2, times[1].first < kNever ? times[1].second : ~0u);
          EXPECT_EQ(b.guarded, dropped);
        }
      }
    }
  }
  EXPECT_GT(ties, 0) << "the sample must contain ties";
  EXPECT_GT(guards, 0) << "the sample must exercise the guard";
  if (!cpu_has_avx()) GTEST_SKIP() << "no AVX on this CPU: pair_best_avx fell back to the scalar kernel";
}
