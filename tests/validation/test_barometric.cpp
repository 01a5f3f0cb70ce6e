// validation.md T11: a dilute elastic gas over a fixed floor relaxes to the barometric
// (Maxwell–Boltzmann) profile: n(z) ∝ exp(−(z − a)/λ), λ = T/(mg), T(z) = T.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "helpers.hpp"
#include "lfo/sim/rng.hpp"

using namespace lfo::sim;
using namespace lfo::sim::validation;

TEST(ValidationT11, BarometricProfileOfADiluteElasticGas) {
  // l_x = l_y = 40, N = 400, e_n = 1, μ = 0 (walls too), E/N = 125.5 ⇒ T = (2/5)(E/N − m g a) = 50,
  // λ = 50. A 20×20 layer at z = 1 with speed √249 in random directions (½v² + g z = 125.5).
  // The gas is dilute: cells (with wide cells) beat neighbour lists here.
  const Params p = params("[box]\nlx=40.0\nly=40.0\n[particles]\nn=400\nrough=false\n[drive]\nshape='none'\n"
                          "[collision]\nnormal_restitution=1.0\nfriction=0.0\n[run]\nduration=1e9\nsample_interval=1e9\n"
                          "[engine]\nneighbours='cells'\ncell_size=4.0\n");
  ParticleStates s;
  Rng rng(2024);
  const double speed = std::sqrt(2 * 124.5);
  for (int iy = 0; iy < 20; ++iy)
    for (int ix = 0; ix < 20; ++ix) {
      s.r.push_back({1.0 + 2.0 * ix, 1.0 + 2.0 * iy, 1.0});
      Vec3 u{rng.normal(), rng.normal(), rng.normal()};
      s.v.push_back((speed / norm(u)) * u);
      s.w.push_back({});
    }
  Simulation sim(p, s);
  sim.advance_to(4000.0);  // ≈ 200 collisions per particle, walls included
  const double lambda = 50.0, a = 0.5;
  double sum_h = 0, cnt = 0, above = 0;
  double T_bin[3] = {0, 0, 0}, n_bin[3] = {0, 0, 0}, v2x = 0, v4x = 0;
  for (int k = 1; k <= 2000; ++k) {
    sim.advance_to(4000.0 + 10.0 * k);
    for (std::size_t i = 0; i < sim.size(); ++i) {
      const double h = sim.position(i).z - a;
      const Vec3 v = sim.velocity(i);
      sum_h += h, cnt += 1, above += h > lambda ? 1 : 0;
      const int b = static_cast<int>(h / lambda);
      if (b < 3) T_bin[b] += norm2(v) / 3, n_bin[b] += 1;
      v2x += v.x * v.x, v4x += v.x * v.x * v.x * v.x;
    }
  }
  // Mean height of an exponential profile is λ (finite-N corrections O(1/N)); the fraction above
  // a + λ is e^{-1}. T(z) flat within 2% for z < 3λ; Maxwellian v_x (kurtosis 3).
  const double fitted = sum_h / cnt;
  const double kurt = (v4x / cnt) / std::pow(v2x / cnt, 2);
  figure("T11", "lambda=" + fmt(fitted) + " (50) fraction above a+lambda=" + fmt(above / cnt) + " (0.367879) T(z) bins=" +
                    fmt(T_bin[0] / n_bin[0]) + "/" + fmt(T_bin[1] / n_bin[1]) + "/" + fmt(T_bin[2] / n_bin[2]) +
                    " kurtosis=" + fmt(kurt, 4) + " events=" + std::to_string(sim.statistics().events));
  EXPECT_NEAR(fitted / lambda, 1.0, 0.02);
  EXPECT_NEAR(above / cnt, std::exp(-1.0), 0.01);
  for (int b = 0; b < 3; ++b) EXPECT_NEAR(T_bin[b] / n_bin[b] / 50.0, 1.0, 0.02) << "bin " << b;
  EXPECT_NEAR(kurt, 3.0, 0.05);
  EXPECT_LT(sim.statistics().max_overlap, 1e-9);
}
