// The engine's cell grid (engine/cell_grid.hpp, physics.md §9.2) and the list-renewal root
// (predict.hpp): membership, face crossings, wraps, the Morton renumbering, the validation of a
// restored grid, and the renewal time that must never be late.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <limits>
#include <cmath>
#include <random>
#include <vector>

#include "lfo/sim/collide.hpp"
#include "lfo/sim/engine/cell_grid.hpp"
#include "lfo/sim/kinematics.hpp"
#include "lfo/sim/predict.hpp"

using namespace lfo::sim;
using lfo::sim::engine::CellGrid;
using lfo::sim::engine::GridBox;

namespace {
/// A 6 × 6 box periodic in x, walls in y, open top, cells ≥ 1.3 d, n particles at random.
CellGrid filled(std::size_t n, std::vector<Vec3>& r, std::uint64_t seed = 7) {
  CellGrid g;
  g.setup(GridBox{6.0, 6.0, 0.0, true, false, false}, 1.3, -1.0 + 0.5, n);
  std::mt19937_64 eng(seed);
  std::uniform_real_distribution<double> x(0.0, 6.0), y(0.5, 5.5), z(0.0, 9.0);
  r.resize(n);
  std::int32_t top = 0;
  for (std::uint32_t i = 0; i < n; ++i) {
    r[i] = {x(eng), y(eng), z(eng)};
    g.locate(i, r[i]);
    top = std::max(top, g.cz[i]);
  }
  g.grow_layers(top + 1);
  for (std::uint32_t i = 0; i < n; ++i) g.insert(i);
  return g;
}
}  // namespace

TEST(CellGrid, LayoutCoversTheCentreRanges) {
  CellGrid g;
  g.setup(GridBox{6.0, 6.0, 0.0, true, false, false}, 1.3, -0.5, 1);
  // Periodic x: 4 cells of 1.5 over [0, 6); walls in y: the centres' range [0.5, 5.5] in 3 of 5/3.
  EXPECT_EQ(g.nx, 4);
  EXPECT_DOUBLE_EQ(g.hx, 1.5);
  EXPECT_EQ(g.ny, 3);
  EXPECT_DOUBLE_EQ(g.hy, 5.0 / 3.0);
  EXPECT_DOUBLE_EQ(g.oy, 0.5);
  EXPECT_EQ(g.nz, 1);  // open top: layers grow on demand
}

TEST(CellGrid, EveryParticleIsListedOnceInItsOwnCell) {
  std::vector<Vec3> r;
  CellGrid g = filled(200, r);
  EXPECT_EQ(g.validate(200), "");
  for (std::uint32_t i = 0; i < 200; ++i) EXPECT_TRUE(g.holds(i, r[i], 0.0)) << i;
  // The 27-cell neighbourhood of a particle holds every particle within one cell width (1.3 d).
  for (std::uint32_t i = 0; i < 200; ++i) {
    std::vector<int> seen(200, 0);
    g.for_each_neighbour(g.cx[i], g.cy[i], g.cz[i], [&](std::uint32_t c, double sx, double, double, int) {
      for (std::int32_t j = g.head[c]; j >= 0; j = g.next[j]) seen[j] = 1 + (sx != 0.0);
    });
    for (std::uint32_t j = 0; j < 200; ++j) {
      double dx = r[i].x - r[j].x;
      dx -= 6.0 * std::round(dx / 6.0);  // minimum image in x
      const double d = std::hypot(dx, r[i].y - r[j].y, r[i].z - r[j].z);
      if (d < 1.3) {
        EXPECT_TRUE(seen[j]) << i << " " << j;
      }
    }
  }
}

TEST(CellGrid, ValidationRefusesAForgedCycleAndAWrongCell) {
  std::vector<Vec3> r;
  CellGrid g = filled(50, r);
  CellGrid cycle = g;
  const std::int32_t h = cycle.head[cycle.index(cycle.cx[0], cycle.cy[0], cycle.cz[0])];
  cycle.next[0] = h == 0 ? 0 : h;  // 0 points back into its own list: a loop
  EXPECT_NE(cycle.validate(50), "");
  CellGrid moved = g;
  moved.cx[3] = (moved.cx[3] + 1) % moved.nx;  // listed in one cell, claims another
  EXPECT_NE(moved.validate(50), "");
  CellGrid out = g;
  out.cz[5] = out.nz;  // beyond the grid
  EXPECT_NE(out.validate(50), "");
  EXPECT_NE(g.validate(49), "");  // arrays of 50 for 49 particles
}

TEST(CellGrid, CrossingsWrapPeriodicFacesAndGrowTheTop) {
  std::vector<Vec3> r;
  CellGrid g = filled(30, r);
  // Walk particle 0 out through +x four times (the periodic axis has 4 cells): it comes back to
  // its cell with its position shifted by −l_x exactly once.
  const std::int32_t cx0 = g.cx[0];
  Vec3 p = r[0];
  for (int k = 0; k < 4; ++k) g.cross(0, 1, p);
  EXPECT_EQ(g.cx[0], cx0);
  EXPECT_DOUBLE_EQ(p.x, r[0].x - 6.0);
  // Up through the top layer: the grid grows a layer.
  const std::int32_t nz = g.nz;
  while (g.cz[0] < g.nz - 1) g.cross(0, 5, p);
  g.cross(0, 5, p);
  EXPECT_EQ(g.nz, nz + 1);
  EXPECT_EQ(g.validate(30), "");
}

TEST(CellGrid, OfferedCrossingIsTheFirstFaceTheFlightMeets) {
  CellGrid g;
  g.setup(GridBox{6.0, 6.0, 0.0, true, false, false}, 1.3, -0.5, 1);
  g.grow_layers(5);
  const Vec3 r{0.2, 2.0, 1.0};  // cell (0, 0 or 1, 1): x in [0, 1.5)
  g.locate(0, r);
  g.insert(0);
  // Moving −x at speed 1: the −x face (periodic) at x = 0 after 0.2, before any other.
  double best = kNever;
  std::uint8_t face = 9;
  g.offer_crossings(0, r, Vec3{-1.0, 0.0, 0.0}, 1.0, [&](double tau, std::uint8_t f) {
    if (tau < best) best = tau, face = f;
  });
  EXPECT_EQ(face, 0);
  EXPECT_NEAR(best, 0.2, 1e-15);
  // At rest under g = 1: the lower z face z0 = −0.5 + h_z at z − z0 = g τ²/2.
  best = kNever;
  g.offer_crossings(0, r, Vec3{0.0, 0.0, 0.0}, 1.0, [&](double tau, std::uint8_t f) {
    if (tau < best) best = tau, face = f;
  });
  const double z0 = g.oz + g.cz[0] * g.hz;
  EXPECT_EQ(face, 4);
  EXPECT_NEAR(best, std::sqrt(2.0 * (r.z - z0)), 1e-12);
}

TEST(CellGrid, MortonOrderIsAPermutationAndKeepsCellsTogether) {
  std::vector<Vec3> r;
  CellGrid g = filled(300, r, 11);
  const std::vector<std::uint32_t> order = g.morton_order();
  std::vector<std::uint32_t> sorted = order;
  std::sort(sorted.begin(), sorted.end());
  for (std::uint32_t k = 0; k < 300; ++k) ASSERT_EQ(sorted[k], k);
  // The particles of one cell are consecutive in the new numbering.
  std::vector<std::uint32_t> cell_of(300);
  for (std::uint32_t k = 0; k < 300; ++k) cell_of[k] = g.index(g.cx[order[k]], g.cy[order[k]], g.cz[order[k]]);
  std::vector<std::uint32_t> runs;
  for (std::uint32_t k = 0; k < 300; ++k)
    if (k == 0 || cell_of[k] != cell_of[k - 1]) runs.push_back(cell_of[k]);
  std::sort(runs.begin(), runs.end());
  EXPECT_EQ(std::adjacent_find(runs.begin(), runs.end()), runs.end());
  g.permute(order);
  g.rebuild();
  EXPECT_EQ(g.validate(300), "");
}

TEST(ListRenewal, ExactWithoutGravityAndNeverLateWithIt) {
  // g = 0: |d0 + v τ| = h at the root (1e-12 relative, a closed form).
  const Vec3 d0{0.03, -0.02, 0.01}, v{0.5, 0.2, -0.7};
  const double tau = list_renewal_time(d0, v, 0.15, 0.0);
  EXPECT_NEAR(norm(d0 + tau * v), 0.15, 1e-12);
  // g = 1: the displacement never exceeds h before the renewal (it may come early, never late):
  // checked on 2000 random flights at 200 points each. Early costs renewals: the median renewal
  // comes at ≥ 95% of the true crossing (measured 0.998, 10% quantile 0.958: a few flights that
  // turn back under gravity stop after four steps well before it).
  std::mt19937_64 eng(3);
  std::normal_distribution<double> n(0.0, 1.0);
  std::vector<double> ratio;
  for (int k = 0; k < 2000; ++k) {
    const Vec3 d{0.05 * n(eng), 0.05 * n(eng), 0.05 * n(eng)}, u{n(eng), n(eng), n(eng)};
    if (norm(d) >= 0.15) continue;
    const double t = list_renewal_time(d, u, 0.15, 1.0);
    ASSERT_GT(t, 0.0);
    for (int s = 0; s <= 200; ++s) {
      const double x = t * s / 200.0;
      ASSERT_LE(norm(d + x * u - Vec3{0.0, 0.0, 0.5 * x * x}), 0.15 * (1 + 1e-12)) << k;
    }
    double hi = t;
    while (norm(d + hi * u - Vec3{0.0, 0.0, 0.5 * hi * hi}) < 0.15) hi *= 1.001;
    ratio.push_back(t / hi);
  }
  std::sort(ratio.begin(), ratio.end());
  std::printf("[figure] list renewal at g = 1: median %.3f, 10%% quantile %.3f of the true crossing\n", ratio[ratio.size() / 2],
              ratio[ratio.size() / 10]);
  EXPECT_GE(ratio[ratio.size() / 2], 0.95);
  EXPECT_EQ(list_renewal_time(Vec3{0.2, 0.0, 0.0}, v, 0.15, 1.0), 0.0);  // already beyond h
}

TEST(WallRules, TcTestGuardSpeedAndNormals) {
  EXPECT_TRUE(tc_elastic(1.0, 1.0 - 0.5e-6, 1e-6));
  EXPECT_FALSE(tc_elastic(1.0, 1.0 - 2e-6, 1e-6));
  EXPECT_FALSE(tc_elastic(0.0, -std::numeric_limits<double>::infinity(), 1e-6));  // never collided
  // u_min = |−g − a_w| t_c/4 (physics.md §3.3): at a_w = −g (free fall of the floor) it vanishes.
  EXPECT_DOUBLE_EQ(resting_guard_speed(1.0, 3.0, 1e-6), 1e-6);
  EXPECT_DOUBLE_EQ(resting_guard_speed(1.0, -1.0, 1e-6), 0.0);
  const Vec3 n[5] = {wall_normal(0), wall_normal(1), wall_normal(2), wall_normal(3), wall_normal(4)};
  EXPECT_EQ(n[0].x, 1.0);
  EXPECT_EQ(n[1].x, -1.0);
  EXPECT_EQ(n[2].y, 1.0);
  EXPECT_EQ(n[3].y, -1.0);
  EXPECT_EQ(n[4].z, 1.0);
  for (const Vec3& m : n) EXPECT_DOUBLE_EQ(norm(m), 1.0);
}
