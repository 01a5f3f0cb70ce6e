// The vibrated floor's energy input, which sets every profile of the column: a dilute gas of
// smooth inelastic spheres (restitution e) over an elastic vibrated floor (e_w = 1), periodic
// 10 × 10 sides, F = N/(l_x l_y) ≲ 1. A dilute isothermal atmosphere that balances the floor's
// input against the collisional loss has the temperature (issue #11; physics.md §6.5 units)
//   θ = ⟨|v|²⟩/3 = ⟨u²⟩ (1 + e_w)(1 + 3e_w) / (2 [√2 π (1 − e²) F + (1 − e_w²)]),
// ⟨u²⟩ the floor's mean-square velocity: S/2 for the sine law, 16 S/(3π²) for the bi-parabolic
// law (v0²/3 with v0 = (4/π) A ω, physics.md §2.1); for e_w = 1, θ = 4⟨u²⟩/(√2 π (1 − e²) F).
// Known corrections (anisotropy, the Enskog factor, a non-uniform T(z)) put the simulated θ
// 0–15% above it. A simulator that handed out the wall's velocity with the wall held fixed
// would give half the input, θ/θ_formula ≈ 0.5: this test catches that.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "helpers.hpp"

using namespace lfo::sim;
using namespace lfo::sim::validation;

namespace {
constexpr double kPi = std::numbers::pi;
// The formula assumes an isothermal atmosphere: heat must spread faster than it is dissipated,
// (1 − e²)(H/λ)² ≈ (1 − e²)(√2 π F)² small (H = θ/g the height, λ the mean free path). At e = 0.8,
// F = 1 that is 3.5 and T(z) falls from 85 at the floor to 65 on average: θ/θ_formula = 0.96.
// At e = 0.9, F = 0.5 it is 0.9 and T(z) varies by ±5% over 0 … 2H: θ/θ_formula = 1.02.
constexpr double kE = 0.9, kF = 0.5;  // N = 50 over 10 × 10

struct Gas {
  double theta = 0, theta_formula = 0;
};

Gas run(const std::string& shape, double A, double S, std::uint64_t seed) {
  const Params p = params("[box]\nlx=10.0\nly=10.0\nx='periodic'\ny='periodic'\n[particles]\nfilling=" + fmt(kF) +
                              "\nrough=false\n[drive]\nshape='" + shape + "'\namplitude=" + fmt(A) + "\nstrength=" + fmt(S) +
                              "\n[collision]\nnormal_restitution=" + fmt(kE) +
                              "\nfriction=0.0\n[wall_collision]\nnormal_restitution=1.0\nfriction=0.0\n"
                              "[init]\nseed=" + std::to_string(seed) +
                              "\n[run]\nduration=1e9\nsample_interval=1e9\n[engine]\nneighbours='cells'\ncell_size=3.3\n");
  Simulation sim(p);
  // Relaxation: the energy's time is 3/((1 − e²) ω_c) ≈ 100 t_g at S = 25 (θ ≈ 130, ω_c ≈ 4√π n √θ
  // ≈ 0.16 per particle per t_g); 3000 t_g is 30 of them. Then 20000 t_g sampled every 0.731 t_g
  // (incommensurate with the drive: every phase of the wall is seen).
  const double t0 = 3000.0, dt = 0.731;
  const int K = 27360;
  sim.advance_to(t0);
  double v2 = 0;
  for (int k = 1; k <= K; ++k) {
    sim.advance_to(t0 + dt * k);
    for (std::size_t i = 0; i < sim.size(); ++i) v2 += norm2(sim.velocity(i));
  }
  Gas g;
  g.theta = v2 / (3.0 * K * static_cast<double>(sim.size()));
  const double u2 = shape == "sine" ? S / 2 : 16 * S / (3 * kPi * kPi);
  g.theta_formula = 4 * u2 / (std::sqrt(2.0) * kPi * (1 - kE * kE) * kF);  // e_w = 1
  EXPECT_LT(sim.statistics().max_overlap, 1e-9);
  return g;
}
}  // namespace

TEST(ValidationDiluteGas, FloorInputSetsTheTemperature) {
  // θ/θ_formula ∈ [1.0, 1.15] at S = 25, 50, 100 (bi-parabolic, A = 0.2); linear in S within 5%;
  // independent of A at fixed S within 3% (A = 0.05 and 0.5 at S = 50); the bi-parabolic/sine
  // ratio 32/(3π²) = 1.0808 within ±3% (the next order in ⟨u⁴⟩/(θ⟨u²⟩) raises it by ≈ 0.4%).
  // The statistical error of each θ is ≈ 1% (N = 50, energy correlation time ≈ 100 t_g, 20000 t_g
  // sampled), a third of the tightest tolerance.
  std::vector<Gas> byS;
  for (double S : {25.0, 50.0, 100.0}) byS.push_back(run("biparabolic", 0.2, S, 1));
  for (std::size_t k = 0; k < byS.size(); ++k) {
    const double r = byS[k].theta / byS[k].theta_formula;
    EXPECT_GE(r, 1.0) << "S index " << k;
    EXPECT_LE(r, 1.15) << "S index " << k;
  }
  // Linear in S: θ/S the same at S = 25, 50, 100 within 5%.
  EXPECT_NEAR((byS[2].theta / 100) / (byS[0].theta / 25), 1.0, 0.05);
  EXPECT_NEAR((byS[1].theta / 50) / (byS[0].theta / 25), 1.0, 0.05);
  const Gas small = run("biparabolic", 0.05, 50, 2), large = run("biparabolic", 0.5, 50, 3);
  EXPECT_NEAR(small.theta / large.theta, 1.0, 0.03);
  EXPECT_NEAR(byS[1].theta / large.theta, 1.0, 0.03);
  const Gas sine = run("sine", 0.2, 50, 4);
  const double ratio = byS[1].theta / sine.theta;
  EXPECT_NEAR(ratio / (32 / (3 * kPi * kPi)), 1.0, 0.03);
  figure("dilute gas", "theta/theta_formula at S=25/50/100 (A=0.2, biparabolic): " + fmt(byS[0].theta / byS[0].theta_formula, 4) +
                           "/" + fmt(byS[1].theta / byS[1].theta_formula, 4) + "/" + fmt(byS[2].theta / byS[2].theta_formula, 4) +
                           "; theta(S=50) at A=0.05/0.2/0.5: " + fmt(small.theta, 5) + "/" + fmt(byS[1].theta, 5) + "/" +
                           fmt(large.theta, 5) + "; sine theta/theta_formula=" + fmt(sine.theta / sine.theta_formula, 4) +
                           "; biparabolic/sine=" + fmt(ratio, 5) + " (1.0808)");
}
