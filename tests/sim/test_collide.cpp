// validation.md T2: Walton's rough-sphere rule (physics.md §4), cases from calc/refcoll.py,
// and its invariants on random inputs.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "lfo/sim/collide.hpp"
#include "lfo/sim/rng.hpp"

using namespace lfo::sim;

namespace {
constexpr double kTol = 1e-12;  // T2: the reference values are given to 1e-12 or better
const CollisionLaw kPaper{0.95, 0.95, 0.1, 0.4, true};

void expect_vec(const Vec3& got, const Vec3& want, double tol, const char* what) {
  EXPECT_NEAR(got.x, want.x, tol) << what << ".x";
  EXPECT_NEAR(got.y, want.y, tol) << what << ".y";
  EXPECT_NEAR(got.z, want.z, tol) << what << ".z";
}
double energy(const SphereVelocity& s, double q) { return 0.5 * norm2(s.v) + 0.5 * q * 0.25 * norm2(s.w); }
}  // namespace

TEST(CollisionRule, P1PairSlidingImpulseIsMuTimesNormal) {
  SphereVelocity i{{1, 0.5, 0}, {0, 0, 2}}, j{{-1, 0, 0.3}, {0.5, 0, 0}};
  const SphereVelocity i0 = i, j0 = j;
  const Vec3 n{-1, 0, 0};  // r1 = 0, r2 = (1,0,0): n from j to i
  const Impulse imp = collide_spheres(i, j, n, 0.5, kPaper, false, TcTangential::smooth);
  EXPECT_TRUE(imp.sliding);
  EXPECT_NEAR(imp.beta, -1 + 1.365 / std::sqrt(2.34), kTol);
  expect_vec(imp.dp, {-1.95, -0.1912132317597294, 0.03824264635194589}, kTol, "dp");
  expect_vec(i.v, {-0.95, 0.3087867682402706, 0.03824264635194589}, kTol, "v1'");
  expect_vec(i.w, {0, -0.1912132317597294, 1.043933841201353}, kTol, "w1'");
  expect_vec(j.v, {0.95, 0.1912132317597294, 0.2617573536480541}, kTol, "v2'");
  expect_vec(j.w, {0.5, -0.1912132317597294, -0.9560661587986472}, kTol, "w2'");
  const double dE = energy(i, 0.4) + energy(j, 0.4) - energy(i0, 0.4) - energy(j0, 0.4);
  EXPECT_NEAR(dE, -0.2627051415451779, kTol);
  EXPECT_NEAR(imp.dissipated, -dE, kTol);
  // Sliding: |Δp_t| = μ |Δp_n|.
  const Vec3 dpn = dot(imp.dp, n) * n;
  EXPECT_NEAR(norm(imp.dp - dpn), 0.1 * norm(dpn), kTol);
  // Normal contact velocity ratio −e_n.
  const Vec3 vc0 = contact_velocity(i0.v, i0.w, 0.5, j0.v, j0.w, 0.5, n);
  const Vec3 vc1 = contact_velocity(i.v, i.w, 0.5, j.v, j.w, 0.5, n);
  EXPECT_NEAR(dot(vc1, n) / dot(vc0, n), -0.95, kTol);
}

TEST(CollisionRule, P2PairStickingReversesTangentialVelocityByBeta0) {
  SphereVelocity i{{1, 0.1, 0}, {}}, j{{-1, 0, 0}, {}};
  const SphereVelocity i0 = i, j0 = j;
  const Vec3 n{-1, 0, 0};
  const Impulse imp = collide_spheres(i, j, n, 0.5, kPaper, false, TcTangential::smooth);
  EXPECT_FALSE(imp.sliding);
  EXPECT_NEAR(imp.beta, 0.95, kTol);
  expect_vec(imp.dp, {-1.95, -0.39 / 14, 0}, kTol, "dp");
  expect_vec(i.w, {0, 0, -1.95 / 14}, kTol, "w1'");
  expect_vec(j.w, {0, 0, -1.95 / 14}, kTol, "w2'");
  const Vec3 vc0 = contact_velocity(i0.v, i0.w, 0.5, j0.v, j0.w, 0.5, n);
  const Vec3 vc1 = contact_velocity(i.v, i.w, 0.5, j.v, j.w, 0.5, n);
  const Vec3 t0 = vc0 - dot(vc0, n) * n, t1 = vc1 - dot(vc1, n) * n;
  expect_vec(t1, -0.95 * t0, kTol, "tangential contact velocity");
  EXPECT_NEAR(energy(i, 0.4) + energy(j, 0.4) - energy(i0, 0.4) - energy(j0, 0.4), -0.09756964285714286, kTol);
}

TEST(CollisionRule, W1FloorMovingUpSticking) {
  SphereVelocity s{{0.3, 0, -1}, {0, 1, 0}};
  const Impulse imp = collide_wall(s, {0, 0, 1}, {0, 0, 0.8}, 0.5, kPaper, false, TcTangential::smooth);
  EXPECT_FALSE(imp.sliding);
  expect_vec(imp.dp, {0.78 / 7, 0, 3.51}, kTol, "dp");
  expect_vec(s.v, {0.3 + 0.78 / 7, 0, 2.51}, kTol, "v'");
  expect_vec(s.w, {0, 0.4428571428571429, 0}, kTol, "w'");
}

TEST(CollisionRule, W2MovingSideWallDrivesThroughFriction) {
  // Side wall x = 0 (n = +x̂) moving at 2 ẑ: the wall's motion enters v_c.
  SphereVelocity s{{-1, 0, 0}, {}};
  const Impulse imp = collide_wall(s, {1, 0, 0}, {0, 0, 2.0}, 0.5, kPaper, false, TcTangential::smooth);
  EXPECT_TRUE(imp.sliding);
  EXPECT_NEAR(imp.beta, -0.65875, kTol);
  expect_vec(imp.dp, {1.95, 0, 0.195}, kTol, "dp");
  expect_vec(s.v, {0.95, 0, 0.195}, kTol, "v'");
  expect_vec(s.w, {0, 0.975, 0}, kTol, "w'");
}

TEST(CollisionRule, TcElasticVariantsConserveEnergy) {
  for (TcTangential tc : {TcTangential::smooth, TcTangential::rough_elastic}) {
    SphereVelocity i{{1, 0.5, 0}, {0, 0, 2}}, j{{-1, 0, 0.3}, {0.5, 0, 0}};
    const double e0 = energy(i, 0.4) + energy(j, 0.4);
    const Impulse imp = collide_spheres(i, j, {-1, 0, 0}, 0.5, kPaper, true, tc);
    EXPECT_NEAR(energy(i, 0.4) + energy(j, 0.4), e0, 1e-14 * e0);
    EXPECT_NEAR(imp.dissipated, 0.0, 1e-15);
    if (tc == TcTangential::smooth) {
      EXPECT_EQ(i.w, (Vec3{0, 0, 2})) << "smooth TC collision leaves spins alone";
    }
  }
  // Smooth spheres (rough = false) never change spin.
  SphereVelocity i{{1, 0.5, 0}, {0, 0, 2}}, j{{-1, 0, 0.3}, {0.5, 0, 0}};
  collide_spheres(i, j, {-1, 0, 0}, 0.5, CollisionLaw{0.9, 0.95, 0.1, 0.4, false}, false, TcTangential::smooth);
  EXPECT_EQ(i.w, (Vec3{0, 0, 2}));
  EXPECT_EQ(j.w, (Vec3{0.5, 0, 0}));
}

TEST(CollisionRule, InvariantsOnRandomContacts) {
  // 1e6 random contacts: momentum and Σ(m r×v + I w) conserved to 1e-13 relative, ΔE ≤ 0 and equal
  // to the closed form, and ΔE = 0 in both elastic limits (T2).
  Rng rng(12345);
  const double inf = std::numeric_limits<double>::infinity();
  const CollisionLaw laws[] = {kPaper, {0.7, -0.3, 0.5, 0.4, true}, {1.0, 0.95, 0.0, 0.4, true}, {1.0, 1.0, inf, 0.4, true},
                               {0.5, 0.2, 0.2, 0.25, true}};
  int approaching = 0;
  for (int trial = 0; trial < 1000000; ++trial) {
    const CollisionLaw& law = laws[trial % 5];
    Vec3 n{rng.normal(), rng.normal(), rng.normal()};
    n *= 1.0 / norm(n);
    const Vec3 rj{rng.uniform(-3, 3), rng.uniform(-3, 3), rng.uniform(-3, 3)};
    const Vec3 ri = rj + n;  // in contact: |r_i − r_j| = 1
    SphereVelocity i{{rng.normal(), rng.normal(), rng.normal()}, {rng.normal(), rng.normal(), rng.normal()}};
    SphereVelocity j{{rng.normal(), rng.normal(), rng.normal()}, {rng.normal(), rng.normal(), rng.normal()}};
    const SphereVelocity i0 = i, j0 = j;
    const double I = law.q * 0.25;
    auto L = [&](const SphereVelocity& a, const SphereVelocity& b) { return cross(ri, a.v) + cross(rj, b.v) + I * (a.w + b.w); };
    const Impulse imp = collide_spheres(i, j, n, 0.5, law, false, TcTangential::smooth);
    if (!imp.approaching) continue;
    ++approaching;
    const double scale = norm(i0.v) + norm(j0.v) + norm(i0.w) + norm(j0.w) + 1.0;
    const Vec3 dP = (i.v + j.v) - (i0.v + j0.v);
    ASSERT_LT(norm(dP), 1e-13 * scale * 4);
    ASSERT_LT(norm(L(i, j) - L(i0, j0)), 1e-13 * scale * 16);  // |r| ≤ 5: lever arms scale the round-off
    const double dE = energy(i, law.q) + energy(j, law.q) - energy(i0, law.q) - energy(j0, law.q);
    const double e0 = energy(i0, law.q) + energy(j0, law.q);
    ASSERT_LE(dE, 1e-13 * e0);
    ASSERT_NEAR(dE, -imp.dissipated, 1e-12 * e0);
    if (law.e_n == 1.0 && (law.mu == 0.0 || (law.beta0 == 1.0 && law.mu == inf))) {
      ASSERT_NEAR(dE, 0.0, 1e-13 * e0);
    }
  }
  EXPECT_GT(approaching, 400000);  // about half the random contacts approach
}
