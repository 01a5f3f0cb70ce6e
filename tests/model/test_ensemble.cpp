// validation.md T12 (extended): the fitted ω₀ — damped-oscillator fit of the spectrum and the
// autocorrelation fit — on synthetic noise-driven damped oscillators with known ω_n and γ, their
// resampled errors, the cushion height on constructed profiles, and the ensemble's bad inputs.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "lfo/model/cushion.hpp"
#include "lfo/model/ensemble.hpp"
#include "lfo/model/lfo_fit.hpp"
#include "lfo/model/models.hpp"
#include "synthetic.hpp"

using namespace lfo::model;

namespace {
constexpr double kPi = std::numbers::pi;
using lfo::test::damped_oscillator;
using lfo::test::synthetic_run;

EnsembleOptions fast_options() {
  EnsembleOptions o;
  o.integrate_odes = false;  // the ODEs' ω₀ is not under test here (test_ode.cpp)
  return o;
}

std::vector<const RunData*> pointers(const std::vector<RunData>& runs) {
  std::vector<const RunData*> p;
  for (const auto& r : runs) p.push_back(&r);
  return p;
}
}  // namespace

// The LFO's Q: the columns give 2.5–4 (lfo-model fit on runs/model-study); here Q = 3.3.
constexpr double kWn = 0.5, kGamma = 0.15;

TEST(LfoFitT12, SpectralAndAutocorrelationFitsFindTheOscillator) {
  // Truths: the PSD's peak √(ω_n² − γ²/2) and the ACF's frequency √(ω_n² − γ²/4).
  const double peak = std::sqrt(kWn * kWn - 0.5 * kGamma * kGamma), wd = std::sqrt(kWn * kWn - 0.25 * kGamma * kGamma);
  std::vector<RunData> runs;
  for (int s = 0; s < 10; ++s) runs.push_back(synthetic_run(1000 + s, kWn, kGamma, 10000));
  const EnsembleAnalysis a = analyse_ensemble(pointers(runs), fast_options());
  // 10 runs × 10000 T: the resampled errors are ≈ 0.3% (printed); 1% is > 3 of them.
  EXPECT_NEAR(a.value("omega0_fit") / peak, 1.0, 0.01);
  EXPECT_NEAR(a.value("omega0_acf") / wd, 1.0, 0.01);
  // τ = 2/γ within 3 of its own errors (a decay time is less sharp than a frequency: ≈ 2%).
  ASSERT_TRUE(a.at("tau_acf").error);
  EXPECT_NEAR(a.value("tau_acf"), 2.0 / kGamma, 3 * *a.at("tau_acf").error);
  EXPECT_NEAR(a.value("Q_fit") / (kWn / kGamma), 1.0, 0.05);
  ASSERT_TRUE(a.at("omega0_fit").error && a.at("omega0_acf").error);
  EXPECT_GT(*a.at("omega0_fit").error, 0.0);
  EXPECT_FALSE(a.fft_fit_disagree);
  std::printf("[figure] T12 fit: omega0_fit/peak = %.5f ± %.5f, omega0_acf/omega_d = %.5f ± %.5f, Q_fit = %.3f (%.3f)\n",
              a.value("omega0_fit") / peak, *a.at("omega0_fit").error / peak, a.value("omega0_acf") / wd,
              *a.at("omega0_acf").error / wd, a.value("Q_fit"), kWn / kGamma);
}

TEST(LfoFitT12, ResampledErrorsCoverTheTruth) {
  // 50 ensembles of 4 runs × 5000 T. The 95% interval value ± t(0.975, R−1) × error (t = 3.182
  // for R = 4) must hold the truth in ≥ 90% of them: a correct error gives ≈ 95%, an error
  // underestimated by 2× gives ≈ 70% (the argmax's old per-run error covered far less).
  const double peak = std::sqrt(kWn * kWn - 0.5 * kGamma * kGamma), wd = std::sqrt(kWn * kWn - 0.25 * kGamma * kGamma);
  const double t = 3.182;
  int cover_fit = 0, cover_acf = 0, n = 0;
  for (int e = 0; e < 50; ++e) {
    std::vector<RunData> runs;
    for (int s = 0; s < 4; ++s) runs.push_back(synthetic_run(5000 + 10 * e + s, kWn, kGamma, 5000));
    const EnsembleAnalysis a = analyse_ensemble(pointers(runs), fast_options());
    ASSERT_TRUE(a.at("omega0_fit").error && a.at("omega0_acf").error) << "ensemble " << e;
    cover_fit += std::fabs(a.value("omega0_fit") - peak) <= t * *a.at("omega0_fit").error;
    cover_acf += std::fabs(a.value("omega0_acf") - wd) <= t * *a.at("omega0_acf").error;
    ++n;
  }
  EXPECT_GE(cover_fit, 45) << "of " << n;
  EXPECT_GE(cover_acf, 45) << "of " << n;
  std::printf("[figure] T12 coverage of the 95%% jackknife intervals: fit %d/50, acf %d/50\n", cover_fit, cover_acf);
}

TEST(LfoFitT12, BootstrapAgreesWithTheJackknife) {
  // Both estimate the same standard error; with 6 runs either scatters by ~30%, so they must
  // agree within a factor 2.
  std::vector<RunData> runs;
  for (int s = 0; s < 6; ++s) runs.push_back(synthetic_run(700 + s, kWn, kGamma, 5000));
  EnsembleOptions o = fast_options();
  const EnsembleAnalysis jk = analyse_ensemble(pointers(runs), o);
  o.resampling = Resampling::bootstrap;
  const EnsembleAnalysis bs = analyse_ensemble(pointers(runs), o);
  EXPECT_EQ(jk.value("omega0_fit"), bs.value("omega0_fit"));  // the estimate itself is not resampled
  const double r = *bs.at("omega0_fit").error / *jk.at("omega0_fit").error;
  EXPECT_GT(r, 0.5);
  EXPECT_LT(r, 2.0);
}

TEST(Ensemble, OneRunHasUnknownErrorsNotZero) {
  // Without block errors (error_blocks = 0) one run's errors are unknown: null, never 0.
  std::vector<RunData> runs{synthetic_run(3, kWn, kGamma, 3000)};
  EnsembleOptions o = fast_options();
  o.error_blocks = 0;
  const EnsembleAnalysis a = analyse_ensemble(pointers(runs), o);
  EXPECT_TRUE(std::isfinite(a.value("omega0_fit")));
  for (const Quantity& q : a.quantities) EXPECT_FALSE(q.error.has_value()) << q.key;
  EXPECT_EQ(a.error_source, "none");
  EXPECT_FALSE(a.warnings.empty());
}

TEST(Ensemble, OneRunsBlockErrorsAreLabelledAndLeaveTheProfileWithout) {
  // By default one run's errors come from 4 blocks of its record: labelled as such, on the
  // series' quantities, and none (null, never 0) on what rests on the run-averaged profile.
  std::vector<RunData> runs{synthetic_run(3, kWn, kGamma, 12000)};
  const EnsembleAnalysis a = analyse_ensemble(pointers(runs), fast_options());
  EXPECT_EQ(a.error_source, "blocks");
  EXPECT_EQ(a.error_blocks, 4u);
  for (const char* k : {"omega0_fit", "omega0_acf", "Q_fit", "A0", "h_g"}) {
    ASSERT_TRUE(a.at(k).error.has_value()) << k;
    EXPECT_GT(*a.at(k).error, 0.0) << k;
  }
  for (const char* k : {"h_cushion", "omega0_cushion", "zeta_edge", "ratio_cushion_fit", "m_s_profile"})
    EXPECT_FALSE(a.at(k).error.has_value()) << k;
  bool said = false;
  for (const auto& w : a.warnings) said = said || w.find("not ensemble errors") != std::string::npos;
  EXPECT_TRUE(said);
}

TEST(Ensemble, ArgmaxErrorIncludesItsBin) {
  // The argmax moves in log-bin steps: its error is at least the bin's w/√12 even when every
  // jackknife subset picks the same bin.
  std::vector<RunData> runs;
  for (int s = 0; s < 4; ++s) runs.push_back(synthetic_run(40 + s, kWn, kGamma, 3000));
  const EnsembleAnalysis a = analyse_ensemble(pointers(runs), fast_options());
  const double bin = a.value("omega0_fft_bin_width");
  EXPECT_GT(bin, 0.0);
  EXPECT_GE(*a.at("omega0_fft").error, bin / std::sqrt(12.0) * (1 - 1e-12));
}

TEST(Ensemble, DiagnosticsFollowTheirDefinitions) {
  std::vector<RunData> runs;
  for (int s = 0; s < 3; ++s) runs.push_back(synthetic_run(60 + s, kWn, kGamma, 3000));
  const EnsembleAnalysis a = analyse_ensemble(pointers(runs), fast_options());
  const double w = a.value("omega0_fit"), h = a.value("h_g");
  EXPECT_NEAR(h, 10.0, 0.05);  // z_cm = 10 + ξ, ⟨ξ⟩ → 0 (σ_ξ = 1 over ~1000 correlation times)
  EXPECT_DOUBLE_EQ(a.value("gamma_eff"), w * w * h);
  EXPECT_DOUBLE_EQ(a.value("h_offset"), h - 1.67 / (w * w));
  EXPECT_DOUBLE_EQ(a.value("m_g_over_m_s"), (140.0 / 25) / (150.0 / 25));
  EXPECT_DOUBLE_EQ(a.value("ratio_thermodynamic_fit"), a.value("omega0_thermodynamic") / w);
  EXPECT_DOUBLE_EQ(a.value("ratio_continuum"), a.value("omega0_continuum") / a.value("omega0_fft"));
  // The synthetic profile: gas 0.2 below ζ = −5, cluster 1.0 up to ζ = 6 (see Cushion tests).
  const double edge = -5.5 + (0.5 * a.value("rho_plateau") - 0.2) / 0.8;
  EXPECT_NEAR(a.value("zeta_edge"), edge, 1e-9);
  EXPECT_NEAR(a.value("h_cushion"), h + edge, 1e-9);
  EXPECT_DOUBLE_EQ(a.value("omega0_cushion"), std::sqrt(1.67 / a.value("h_cushion")));
}

TEST(Ensemble, AnEnsembleWithoutAPeakIsNotAnLfo) {
  // A column that drifts instead of oscillating (the A = 4, S = 64–100 beds of the column study,
  // whose stroboscopic z_cm switches between a period-1 and a period-2 bounce): an overdamped
  // relaxation with τ = 2000 t_g, whose PSD ∝ 1/(ω² + τ⁻²) falls monotonically from 10 Δω on.
  // Its argmax is the window's lowest point, so it must be flagged and kept out of the power
  // laws, which the oscillators at three other S still make (3 points, the minimum).
  auto drifting = [](std::uint64_t seed, double S) {
    RunData r = synthetic_run(seed, kWn, kGamma, 3000);
    const double a = std::exp(-r.sample_interval / 2000.0);
    std::mt19937_64 eng(seed);
    std::normal_distribution<double> n(0.0, 1.0);
    double x = 0;
    for (double& z : r.z_cm.values) z = 10.0 + (x = a * x + std::sqrt(1 - a * a) * n(eng));
    r.strength = S, r.ensemble_key = "drift";
    return r;
  };
  std::vector<RunData> drift;
  for (int s = 0; s < 3; ++s) drift.push_back(drifting(90 + s, 100));
  const EnsembleAnalysis d = analyse_ensemble(pointers(drift), fast_options());
  EXPECT_TRUE(d.peak.at_window_edge);
  EXPECT_FALSE(d.lfo_resolved);
  std::vector<EnsembleAnalysis> all{d};
  for (double S : {64.0, 144.0, 400.0}) {
    std::vector<RunData> runs;
    for (int s = 0; s < 3; ++s) runs.push_back(synthetic_run(100 + s + static_cast<int>(S), kWn, kGamma, 3000));
    for (auto& r : runs) r.strength = S;
    all.push_back(analyse_ensemble(pointers(runs), fast_options()));
    all.back().S = S;
    EXPECT_TRUE(all.back().lfo_resolved) << "S = " << S;
    EXPECT_FALSE(all.back().peak.at_window_edge) << "S = " << S;
  }
  all.front().S = 100;
  for (const PowerLawRow& row : power_laws(all)) EXPECT_EQ(row.law.points, 3u) << row.quantity;
  EXPECT_FALSE(power_laws(all).empty());
  // A slow oscillation (the column study's A = 1, S = 25 seed that fell into its denser state):
  // ω_n = 0.06 over 3000 T is ≈ 15 Δω, so no plateau lies below it ([10 Δω, ω₀/5] is empty) and
  // I₀ is undefined: not an LFO, whether or not the fit converges.
  std::vector<RunData> slow;
  for (int s = 0; s < 3; ++s) slow.push_back(synthetic_run(300 + s, 0.06, 0.02, 3000));
  const EnsembleAnalysis w = analyse_ensemble(pointers(slow), fast_options());
  EXPECT_FALSE(std::isfinite(w.value("I0")));
  EXPECT_FALSE(w.peak.at_window_edge);  // the argmax is the slow peak itself, not the edge
  EXPECT_FALSE(w.lfo_resolved);
}

TEST(Ensemble, DuplicateFoldersAndSeedsAreRefused) {
  std::vector<RunData> runs{synthetic_run(1, kWn, kGamma, 200), synthetic_run(1, kWn, kGamma, 200)};
  runs[1].dir = "synthetic-1b";
  EXPECT_THROW(group_ensembles(runs), InputError);  // same config and seed: one realisation
  runs[1].seed = 2;
  EXPECT_EQ(group_ensembles(runs).size(), 1u);
  runs[1].dir = runs[0].dir;
  EXPECT_THROW(group_ensembles(runs), InputError);  // the same folder twice
  runs[1].dir = "synthetic-2";
  runs[1].ensemble_key = "another";
  EXPECT_EQ(group_ensembles(runs).size(), 2u);
  const std::vector<const RunData*> mixed{&runs[0], &runs[1]};
  EXPECT_THROW(analyse_ensemble(mixed), InputError);
}

TEST(Cushion, StepProfileGivesTheRampCrossing) {
  // Gas ρ_g = 0.2 below ζ_e = −5, cluster ρ_c = 1 above. The 1 d box average turns the step into
  // a ramp over [ζ_e − ½, ζ_e + ½]; it crosses f ρ_c at ζ_e − ½ + (f ρ_c − ρ_g)/(ρ_c − ρ_g).
  BinnedProfile p;
  p.bin = 0.25;
  for (int i = 0; i < 80; ++i) {
    const double z = -10 + 0.25 * (i + 0.5);
    p.centre.push_back(z);
    p.value.push_back(z < -5 ? 0.2 : (z < 6 ? 1.0 : 0.0));
  }
  for (double f : {0.4, 0.5, 0.6}) {
    const Cushion c = cushion_height(p, 12.0, f);
    // The plateau: the cluster's bins and its smoothed shoulders above 0.8 (0.875 at the top):
    // ≈ 0.995, within 1% of ρ_c.
    EXPECT_NEAR(c.rho_plateau, 1.0, 0.01);
    EXPECT_NEAR(c.zeta_edge, -5.5 + (f * c.rho_plateau - 0.2) / 0.8, 1e-9) << f;  // the ramp is linear between bin centres
    EXPECT_NEAR(c.h_cushion, 12.0 + c.zeta_edge, 1e-12);
  }
  const Cushion c = cushion_height(p, 12.0);
  EXPECT_NEAR(omega0_cushion(c.h_cushion), std::sqrt(1.67 / (12.0 + c.zeta_edge)), 1e-12);
}

TEST(Cushion, LayeredClusterDoesNotStopTheWalkInAGap) {
  // The cluster's layers (period 0.9 d, ρ swinging 0.2 ↔ 1.8): without the 1 d average the walk
  // from ζ = 0 stops in the first gap (|ζ_edge| < 1); with it the edge is the ramp's, within
  // 0.15 d (the average leaves a ripple of |sinc(π/0.9)| ≈ 10% of the swing).
  BinnedProfile p;
  p.bin = 0.25;
  for (int i = 0; i < 80; ++i) {
    const double z = -10 + 0.25 * (i + 0.5);
    p.centre.push_back(z);
    p.value.push_back(z < -5 ? 0.2 : (z < 6 ? 1.0 + 0.8 * std::cos(2 * kPi * z / 0.9) : 0.0));
  }
  const Cushion raw = cushion_height(p, 12.0, 0.5, 0.0);
  EXPECT_GT(raw.zeta_edge, -1.0);
  const Cushion smooth = cushion_height(p, 12.0, 0.5);
  EXPECT_NEAR(smooth.zeta_edge, -5.125, 0.15);
}

TEST(Cushion, ProfilesWithoutAClusterAreRefusedWithAReason) {
  BinnedProfile p;
  p.bin = 0.25;
  for (int i = 0; i < 40; ++i) p.centre.push_back(-5 + 0.25 * (i + 0.5)), p.value.push_back(0.0);
  EXPECT_THROW(cushion_height(p, 10.0), InputError);  // zero everywhere
  for (std::size_t i = 0; i < p.value.size(); ++i) p.value[i] = p.centre[i] > 1 ? 1.0 : 0.05;  // cluster above z_cm only
  try {
    cushion_height(p, 10.0);
    FAIL() << "a profile without a cluster below z_cm gave a cushion";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("no dense cluster"), std::string::npos) << e.what();
  }
  for (std::size_t i = 0; i < p.value.size(); ++i) p.value[i] = 1.0;  // dense down to the lowest bin
  EXPECT_THROW(cushion_height(p, 10.0), InputError);
  EXPECT_THROW(cushion_height(p, 10.0, 1.5), InputError);  // f outside (0, 1)
  BinnedProfile empty;
  EXPECT_THROW(cushion_height(empty, 10.0), InputError);
}
