// The phase classifier (physics.md §8): each rule on constructed indicator sets, their order, the
// indicators on constructed observer data, and bad thresholds.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "lfo/model/models.hpp"
#include "lfo/model/phase.hpp"

namespace {

using namespace lfo::model;

/// A Leidenfrost indicator set of the column at A = 1, S = 400 (the values lfo measures there).
PhaseIndicators leidenfrost() {
  PhaseIndicators i;
  i.z_max = 18, i.phi_max = 0.49, i.phi_bot = 0.026, i.phi_bot_max = 0.046, i.density_inversion = 18.5, i.lift = 17.5;
  i.inhomogeneity = 0.01, i.mean_flow = 1e-4, i.rolls = 0, i.persistent_windows = 0, i.c2 = 0.6, i.x_mode = 1, i.x_mode_share = 0.4,
  i.kurtosis = 3.5;
  return i;
}

TEST(PhaseRules, EachRuleOnItsOwnIndicators) {
  EXPECT_EQ(classify(leidenfrost(), 5.0).phase, Phase::leidenfrost);
  EXPECT_EQ(classify(leidenfrost(), 20.0).phase, Phase::leidenfrost);  // H = 0.01 < 0.1

  PhaseIndicators gas = leidenfrost();
  gas.phi_max = 0.05, gas.density_inversion = 1.0;
  EXPECT_EQ(classify(gas, 20.0).phase, Phase::gas);

  PhaseIndicators conv = leidenfrost();
  conv.mean_flow = 0.2, conv.inhomogeneity = 0.3, conv.rolls = 2, conv.persistent_windows = 3;
  EXPECT_EQ(classify(conv, 20.0).phase, Phase::convection);
  // H is not meaningful below l_x = 10: a column never convects.
  EXPECT_NE(classify(conv, 5.0).phase, Phase::convection);
  conv.persistent_windows = 1, conv.windows = 5;  // one window of five: not persistent
  EXPECT_NE(classify(conv, 20.0).phase, Phase::convection);

  PhaseIndicators und = leidenfrost();
  und.c2_flight = -0.8, und.x_mode = 1, und.x_mode_share = 0.8;
  EXPECT_EQ(classify(und, 40.0).phase, Phase::undulations);
  und.x_mode_share = 0.2;  // no dominant mode: not undulations
  EXPECT_NE(classify(und, 40.0).phase, Phase::undulations);

  PhaseIndicators bed;
  bed.phi_max = 0.55, bed.z_max = 3, bed.phi_bot = 0.45, bed.phi_bot_max = 0.6, bed.density_inversion = 1.2, bed.lift = 2.5;
  bed.inhomogeneity = 0.02, bed.mean_flow = 0.001, bed.c2 = 0.2, bed.x_mode_share = 0.2, bed.kurtosis = 2.5;
  EXPECT_EQ(classify(bed, 40.0).phase, Phase::bouncing_bed);
  bed.kurtosis = 8;
  EXPECT_EQ(classify(bed, 40.0).phase, Phase::bursts);

  PhaseIndicators none = bed;
  none.phi_bot_max = 0.3, none.density_inversion = 1.7;  // neither a bed nor floating
  EXPECT_EQ(classify(none, 40.0).phase, Phase::unclassified);
}

TEST(PhaseRules, OrderDecidesWhereRulesOverlap) {
  // A set that satisfies convection and Leidenfrost-like inversion: rule 2 comes first.
  PhaseIndicators i = leidenfrost();
  i.mean_flow = 0.1, i.inhomogeneity = 0.2, i.rolls = 1, i.persistent_windows = 2;
  EXPECT_EQ(classify(i, 40.0).phase, Phase::convection);
  // Gas (rule 1) before everything: a dilute run with a noisy C2.
  i.phi_max = 0.1, i.density_inversion = 1.1, i.c2_flight = -0.9, i.x_mode_share = 0.9;
  EXPECT_EQ(classify(i, 40.0).phase, Phase::gas);
  // Undulations (3) before Leidenfrost (4).
  PhaseIndicators u = leidenfrost();
  u.c2_flight = -0.7, u.x_mode_share = 0.9;
  EXPECT_EQ(classify(u, 40.0).phase, Phase::undulations);
}

TEST(PhaseRules, ThresholdsAreParameters) {
  PhaseThresholds t;
  PhaseIndicators i = leidenfrost();
  t.set("leidenfrost_di", 20.0);  // DI = 18.5 no longer counts as an inversion
  EXPECT_EQ(classify(i, 5.0, t).phase, Phase::unclassified);
  EXPECT_THROW(t.set("leidenfrost_di", -1.0), InputError);
  EXPECT_THROW(t.set("convection_windows", 2.5), InputError);  // an integer threshold
  EXPECT_THROW(t.set("no_such", 1.0), InputError);
  EXPECT_EQ(PhaseThresholds::names().size(), 19u);
}

/// Observer data of a box l_x × l_y with nx columns, one window, a dense layer of density rho at
/// rows [z0, z0 + 3) with the given V_z(x), and gas elsewhere.
PhaseData constructed(std::size_t nx, double rho, std::function<double(double)> vz_of_x, double T = 1.0) {
  PhaseData d;
  d.present = true;
  d.lx = static_cast<double>(nx), d.ly = 5, d.bin = 1.0, d.nx = nx, d.rows = 30;
  d.window_samples = {2000, 2000, 2000};
  for (std::size_t k = 0; k < 120; ++k) {
    const double z = (static_cast<double>(k) + 0.5) * 0.25;
    d.phi_floor.centre.push_back(z);
    d.phi_floor.value.push_back(z > 10 && z < 13 ? 0.5 : 0.03);
  }
  d.phi_floor.bin = 0.25;
  d.phi_bot.assign(20, 0.04);
  for (std::size_t w = 0; w < 3; ++w)
    for (std::size_t iz = 0; iz < d.rows; ++iz)
      for (std::size_t ix = 0; ix < nx; ++ix) {
        const double x = (static_cast<double>(ix) + 0.5);
        const bool dense = iz >= 10 && iz < 13;
        d.density.push_back(dense ? rho : 0.05);
        d.vx.push_back(0.0), d.vy.push_back(0.0), d.vz.push_back(dense ? vz_of_x(x) : 0.0), d.temperature.push_back(T);
      }
  return d;
}

TEST(PhaseIndicatorsFromData, RollsMeanFlowAndInversion) {
  // V_z(x) = U sin(2π x/λ) over l_x = 40 with λ = 20: sign changes at x = 10, 20, 30 → R = 3
  // (the smoothing over 5 bins keeps them: λ/2 = 10 bins per lobe).
  const double U = 0.5;
  const PhaseData d = constructed(40, 0.9, [&](double x) { return U * std::sin(2 * std::numbers::pi * x / 20.0); });
  const PhaseIndicators i = phase_indicators(d);
  EXPECT_EQ(i.rolls, 3);
  // K_mf = Σ c|V|²/Σ c 3T over the rows within 3 d of z'_max = 10.125: the three dense rows
  // (c ∝ 0.9, ⟨V_z²⟩ = U²/2: the discrete mean of sin² over whole wavelengths is exactly 1/2) and
  // three gas rows below (c ∝ 0.05, V = 0), T = 1 everywhere: 0.9 (U²/2) / (3 (0.9 + 0.05)).
  EXPECT_NEAR(i.mean_flow, 0.9 * U * U / 2 / (3.0 * 0.95), 1e-12);
  EXPECT_NEAR(i.z_max, 10.125, 1e-12);  // the first bin of the maximum
  EXPECT_NEAR(i.density_inversion, 0.5 / 0.03, 1e-9);
  EXPECT_NEAR(i.inhomogeneity, 0.0, 1e-12);  // every column holds the same mass
  EXPECT_EQ(i.persistent_windows, 0);       // H = 0 < 0.15: no window convects
  ASSERT_EQ(i.window_rolls.size(), 3u);
}

TEST(PhaseIndicatorsFromData, NoiseBelowTheFloorMakesNoRolls) {
  // V_z alternating ±0.01 per bin (sampling noise) with T = 1: |V| < 0.1 √3 → R = 0.
  const PhaseData d = constructed(40, 0.9, [](double x) { return (static_cast<int>(x) % 2 ? 0.01 : -0.01); });
  EXPECT_EQ(phase_indicators(d).rolls, 0);
}

TEST(PhaseIndicatorsFromData, PeriodDoublingAndKurtosis) {
  // h(x, n) = 5 + (−1)^n cos(2π x/l_x): the bed bends with period 2T → C2 = −1 exactly, mode 1
  // carries all the power.
  PhaseData d = constructed(20, 0.9, [](double) { return 0.0; });
  const std::size_t ns = 200;
  for (std::size_t n = 0; n < ns; ++n)
    for (std::size_t x = 0; x < 20; ++x)
      d.bed_height.push_back(5 + (n % 2 ? -1.0 : 1.0) * std::cos(2 * std::numbers::pi * (static_cast<double>(x) + 0.5) / 20.0));
  // Gaussian kinetic energies: κ → 3 (the sample kurtosis of 20000 normals is 3 ± 0.035, 1σ).
  std::mt19937_64 rng(7);
  std::normal_distribution<double> gauss(100.0, 5.0);
  for (int k = 0; k < 20000; ++k) d.strobe_kinetic.push_back(gauss(rng));
  const PhaseIndicators i = phase_indicators(d);
  EXPECT_NEAR(i.c2, -1.0, 1e-12);
  EXPECT_EQ(i.x_mode, 1);
  EXPECT_NEAR(i.x_mode_share, 1.0, 1e-12);
  EXPECT_NEAR(i.kurtosis, 3.0, 0.15);  // 4σ
}

TEST(PhaseIndicatorsFromData, UndulationsOfAPeriodTwoBedAreSeenOneFlightApart) {
  // A bed bouncing with period 2T: its mean height alternates at the strobes (in the air, on the
  // floor), and its shape flips from one flight to the next, 2T later: h(x, n) = 5 + 3 (−1)^n +
  // s_n cos(2π x/l_x) with s_n = +1, +1, −1, −1, … Consecutive strobes belong to one flight, so
  // C2 = 0 exactly; two apart, C2 = −1; bed_doubling = −1, and one flight apart C2 = −1.
  PhaseData d = constructed(20, 0.9, [](double) { return 0.0; });
  for (std::size_t n = 0; n < 200; ++n)
    for (std::size_t x = 0; x < 20; ++x)
      d.bed_height.push_back(5 + 3 * (n % 2 ? -1.0 : 1.0) +
                             ((n / 2) % 2 ? -1.0 : 1.0) * std::cos(2 * std::numbers::pi * (static_cast<double>(x) + 0.5) / 20.0));
  const PhaseIndicators i = phase_indicators(d);
  EXPECT_NEAR(i.c2, 0.0, 0.02);  // the sum of s_n s_{n+1} over 199 lags: ±1 term of 199
  EXPECT_NEAR(i.c2_2t, -1.0, 1e-12);
  EXPECT_NEAR(i.bed_doubling, -1.0, 0.02);
  EXPECT_NEAR(i.c2_flight, -1.0, 1e-12);
  EXPECT_EQ(i.x_mode, 1);
}

TEST(PhaseIndicatorsFromData, ATransientInTheFirstWindowIsNoBurst) {
  // Gaussian energies (κ = 3) whose first 2% are 3× higher (a state still relaxing): the whole
  // series has κ ≫ 5, every one of the three windows but the first has κ ≈ 3, and the rule reads
  // the smallest, so the bed stays a bed. Recurring eruptions (one in 50 samples, in every
  // window) keep κ > 5 in each window and make bursts.
  PhaseData d = constructed(20, 0.9, [](double) { return 0.0; });
  std::mt19937_64 rng(3);
  std::normal_distribution<double> gauss(100.0, 5.0);
  for (int k = 0; k < 3000; ++k) d.strobe_kinetic.push_back(gauss(rng) * (k < 60 ? 3.0 : 1.0));
  PhaseIndicators i = phase_indicators(d);
  EXPECT_GT(i.kurtosis_all, 5.0);
  EXPECT_NEAR(i.kurtosis, 3.0, 0.5);  // 1000 normals: κ = 3 ± 0.15 (1σ); ±0.5 is > 3σ
  i.phi_bot_max = 0.6, i.density_inversion = 1.2, i.lift = 2, i.phi_max = 0.6, i.c2 = 0, i.x_mode_share = 0.1;
  EXPECT_EQ(classify(i, 20.0).phase, Phase::bouncing_bed);
  for (std::size_t k = 0; k < d.strobe_kinetic.size(); ++k) d.strobe_kinetic[k] = gauss(rng) * (k % 50 == 7 ? 3.0 : 1.0);
  PhaseIndicators j = phase_indicators(d);
  EXPECT_GT(j.kurtosis, 5.0);
  j.phi_bot_max = 0.6, j.density_inversion = 1.2, j.lift = 2, j.phi_max = 0.6, j.c2 = 0, j.x_mode_share = 0.1;
  EXPECT_EQ(classify(j, 20.0).phase, Phase::bursts);
}

TEST(PhaseIndicatorsFromData, RefusesARunWithoutTheObserver) {
  PhaseData d;
  EXPECT_THROW(phase_indicators(d), InputError);
  PhaseData bad = constructed(10, 0.9, [](double) { return 0.0; });
  bad.vz.pop_back();
  EXPECT_THROW(phase_indicators(bad), InputError);
}

}  // namespace

namespace {
/// Two counter-rotating roll pairs over l_x = 40 (V_z = U sin(2πx/20): R = 3) in a layer whose
/// density varies across x (H = 0.5/√2 ≈ 0.35 > 0.15): convection in every window; `windows` of them.
PhaseData convecting(std::size_t windows) {
  PhaseData d = constructed(40, 0.9, [](double x) { return 0.5 * std::sin(2 * std::numbers::pi * x / 20.0); });
  const std::size_t plane = d.rows * d.nx;
  for (std::size_t w = 0; w < 3; ++w)
    for (std::size_t iz = 10; iz < 13; ++iz)
      for (std::size_t ix = 0; ix < d.nx; ++ix)
        d.density[w * plane + iz * d.nx + ix] *= 1 + 0.5 * std::sin(2 * std::numbers::pi * (static_cast<double>(ix) + 0.5) / 40.0);
  d.window_samples.resize(windows);
  for (auto* v : {&d.density, &d.vx, &d.vy, &d.vz, &d.temperature}) v->resize(windows * plane);
  return d;
}
}  // namespace

TEST(PhaseShortRuns, AOneWindowRunOfAConvectingBoxIsConvection) {
  // The persistence rule needs 2 consecutive windows; a run with one is judged on the one it has,
  // and phase_rule says the persistence was not tested (issue #21 item 5).
  const PhaseResult one = classify(convecting(1));
  EXPECT_EQ(one.phase, Phase::convection) << one.rule;
  EXPECT_EQ(one.indicators.windows, 1);
  EXPECT_NE(one.rule.find("persistence not tested"), std::string::npos) << one.rule;
  const PhaseResult three = classify(convecting(3));
  EXPECT_EQ(three.phase, Phase::convection);
  EXPECT_EQ(three.indicators.persistent_windows, 3);
  EXPECT_EQ(three.rule.find("not tested"), std::string::npos) << three.rule;
  // With convection_windows = 3, a two-window run is judged on both; a one-window run whose only
  // window does not convect is not convection.
  PhaseThresholds t;
  t.convection_windows = 3;
  EXPECT_EQ(classify(convecting(2), t).phase, Phase::convection);
  PhaseData still = convecting(1);
  for (double& v : still.vz) v = 0.0;
  EXPECT_NE(classify(still).phase, Phase::convection);
}

TEST(PhaseShortRuns, TheOtherRulesNeedOneWindow) {
  // A floating layer without flow (Leidenfrost) and the same at a gas's density: one window or
  // three, the same label (only the convection rule reads windows; the kurtosis takes the
  // smallest over as many parts as there are windows, here none to take).
  for (std::size_t w : {1u, 3u}) {
    PhaseData d = constructed(40, 0.9, [](double) { return 0.0; });
    const std::size_t plane = d.rows * d.nx;
    d.window_samples.resize(w);
    for (auto* v : {&d.density, &d.vx, &d.vy, &d.vz, &d.temperature}) v->resize(w * plane);
    EXPECT_EQ(classify(d).phase, Phase::leidenfrost) << w << " windows: " << classify(d).rule;
    for (auto& p : d.phi_floor.value) p = 0.05;  // no dense region: φ_max = 0.05, DI = 1
    EXPECT_EQ(classify(d).phase, Phase::gas) << w << " windows: " << classify(d).rule;
  }
}
