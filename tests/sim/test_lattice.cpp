// The initial lattice (physics.md §1.3): no overlaps, inside the box, reproducible from the seed.
#include <gtest/gtest.h>

#include <cmath>

#include "lfo/sim/config.hpp"
#include "lfo/sim/lattice.hpp"

using namespace lfo::sim;

namespace {
void expect_valid(const Params& p, const ParticleStates& s) {
  const auto n = s.r.size();
  ASSERT_EQ(static_cast<std::int64_t>(n), p.derived.n);
  for (std::size_t i = 0; i < n; ++i) {
    if (p.box.x == SideBoundary::wall) {
      EXPECT_GE(s.r[i].x, 0.5);
      EXPECT_LE(s.r[i].x, p.box.lx - 0.5);
    }
    if (p.box.y == SideBoundary::wall) {
      EXPECT_GE(s.r[i].y, 0.5);
      EXPECT_LE(s.r[i].y, p.box.ly - 0.5);
    }
    if (p.box.z == ZBoundary::open) {
      EXPECT_GE(s.r[i].z, p.drive.amplitude + 0.5) << "above the highest floor position";
    }
    for (std::size_t j = 0; j < i; ++j) {
      Vec3 d = s.r[i] - s.r[j];
      if (p.box.x == SideBoundary::periodic) d.x -= p.box.lx * std::round(d.x / p.box.lx);
      if (p.box.y == SideBoundary::periodic) d.y -= p.box.ly * std::round(d.y / p.box.ly);
      if (p.box.z == ZBoundary::periodic) d.z -= p.box.lz * std::round(d.z / p.box.lz);
      // spacing 1.25 − 2·0.1 = 1.05 is the smallest possible distance between perturbed sites.
      ASSERT_GE(norm(d), 1.05 - 1e-12) << i << " " << j;
    }
  }
}
}  // namespace

TEST(Lattice, ColumnHasNoOverlapAndStaysInside) {
  const Params p = default_config();
  const ParticleStates s = initial_state(p);
  expect_valid(p, s);
  // 5×5 box: four sites per row (0.625 … 4.375), so 16 per layer and 19 layers for 300.
  const LatticeShape shape = lattice_shape(p);
  EXPECT_EQ(shape.nx, 4);
  EXPECT_EQ(shape.ny, 4);
  EXPECT_NEAR(shape.x0, 0.625, 1e-15);
}

TEST(Lattice, PeriodicBoxIsFilledEvenlyWithZeroMomentumAndExactTemperature) {
  const Params p = parse_config(
      "[box]\nlx=10.0\nly=10.0\nlz=10.0\nx='periodic'\ny='periodic'\nz='periodic'\n[particles]\nn=500\n"
      "[drive]\nshape='none'\n[gravity]\ng=0.0\n[run]\nduration=1.0\n[init]\ntemperature=2.0\n");
  const ParticleStates s = initial_state(p);
  expect_valid(p, s);
  Vec3 mom{};
  double k = 0;
  for (const auto& v : s.v) mom += v, k += norm2(v);
  EXPECT_NEAR(norm(mom), 0.0, 1e-11);                // sum of 500 O(1) numbers: round-off ~1e-13
  EXPECT_NEAR(k / (3.0 * 500), 2.0, 1e-12);          // rescaled to m<v²>/3 = T exactly
  double top = 0;
  for (const auto& r : s.r) top = std::max(top, r.z);
  EXPECT_GT(top, 8.0) << "spread over the whole box, not only the bottom layers";
}

TEST(Lattice, SameSeedSameBitsOtherSeedOtherState) {
  const Params p = default_config();
  const ParticleStates a = initial_state(p), b = initial_state(p);
  EXPECT_EQ(a.r, b.r);
  EXPECT_EQ(a.v, b.v);
  const ParticleStates c = initial_state(default_config(std::vector<std::string>{"init.seed=2"}));
  EXPECT_NE(a.r, c.r);
}
