// Welch's estimate and the LFO peak test (spectrum.hpp): the estimate against analytic spectra
// (white noise, AR(2), the noise-driven damped oscillator) for bias, for the scatter its degrees
// of freedom promise and for the coverage of its χ² intervals; the peak test's false-positive
// rate on red noise and its power on a Q = 3 oscillator at the main job's record (4 runs of
// 10000 T of the column, ω = 20, the LFO at ω₀ ≈ 0.4); one run's block errors (T12, one run).
#include <gsl/gsl_cdf.h>
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "lfo/model/ensemble.hpp"
#include "lfo/model/models.hpp"
#include "lfo/model/spectrum.hpp"
#include "synthetic.hpp"

using namespace lfo::model;

namespace {
constexpr double kPi = std::numbers::pi;

TimeSeries white(std::uint64_t seed, std::size_t K, double dt) {
  std::mt19937_64 eng(seed);
  std::normal_distribution<double> n(0.0, 1.0);
  TimeSeries s;
  s.dt = dt;
  for (std::size_t k = 0; k < K; ++k) s.values.push_back(n(eng));
  return s;
}

/// Over the bins with ω in [lo, hi]: the mean of P̂/P, the variance of P̂/P, and the fraction of
/// bins whose 95% χ²_ν interval [P̂ ν/χ²(0.975), P̂ ν/χ²(0.025)] holds P.
struct Against {
  double mean = 0, var = 0, coverage = 0;
  std::size_t bins = 0;
};
template <class F>
Against against(const Spectrum& s, double lo, double hi, F truth) {
  Against a;
  const double qlo = gsl_cdf_chisq_Pinv(0.025, s.dof), qhi = gsl_cdf_chisq_Pinv(0.975, s.dof);
  double sum = 0, sum2 = 0, in = 0;
  for (std::size_t j = 0; j < s.omega.size(); ++j) {
    if (s.omega[j] < lo || s.omega[j] > hi) continue;
    const double r = s.psd[j] / truth(s.omega[j]);
    sum += r, sum2 += r * r, ++a.bins;
    if (r * s.dof / qhi <= 1 && 1 <= r * s.dof / qlo) ++in;
  }
  const double n = static_cast<double>(a.bins);
  a.mean = sum / n, a.var = sum2 / n - a.mean * a.mean, a.coverage = in / n;
  return a;
}

/// The main job's drive (A = 1, S = 400: ω = 20), the column's LFO (ω₀ ≈ 0.4, Q ≈ 3-5) and its
/// record: 10000 T per run, 4 runs.
constexpr double kOmega = 20, kPeriods = 10000;
constexpr std::size_t kRuns = 4;

EnsembleOptions quick() {
  EnsembleOptions o;
  o.integrate_odes = false;  // the ODEs are not under test (test_ode.cpp)
  o.error_blocks = 0;        // nor one run's errors, except where asked
  return o;
}
}  // namespace

TEST(Welch, WhiteNoiseHasItsLevelAndTheScatterItsDofPromise) {
  const double dt = 0.05;
  const Spectrum s = welch(white(1, 200000, dt), 2000);
  // (200000 − 2000)/1000 + 1 = 199 half-overlapping segments; for the Hann window Percival &
  // Walden's ν is 2·199/(1 + 2·(1/6)²·(198/199)) ≈ 1.89·199.
  EXPECT_EQ(s.segments, 199u);
  EXPECT_NEAR(s.dof / (2.0 * 199 / (1 + 2.0 / 36 * 198 / 199)), 1.0, 1e-3);
  ASSERT_EQ(s.bin_correlation.size(), 3u);
  EXPECT_NEAR(s.bin_correlation[0], 4.0 / 9, 1e-9);  // the Hann window's neighbouring bins
  EXPECT_NEAR(s.bin_correlation[1], 1.0 / 36, 1e-9);
  EXPECT_NEAR(s.bin_correlation[2], 0.0, 1e-9);
  // Unit-variance white noise: P = 2Δt. Over ~1000 bins the mean ratio has σ ≈ √(2/ν/1000·1.9) ≈ 0.003;
  // 0.01 is 3σ. The variance of P̂/P is 2/ν; its own estimate scatters by ≈ 7% over these bins
  // (correlated neighbours), so 15% allows 2σ.
  const Against a = against(s, 0.0, 1e9, [&](double) { return 2 * dt; });
  EXPECT_NEAR(a.mean, 1.0, 0.01);
  EXPECT_NEAR(a.var / (2.0 / s.dof), 1.0, 0.15);
  EXPECT_NEAR(a.coverage, 0.95, 0.02);  // ~1000 bins, effectively ~400 independent: σ ≈ 0.011
  std::printf("[figure] Welch white noise: mean %.4f, var/(2/nu) %.3f, 95%% coverage %.3f over %zu bins, nu = %.1f\n", a.mean,
              a.var / (2.0 / s.dof), a.coverage, a.bins, s.dof);
}

TEST(Welch, BandAveragesScatterAsTheirDofSay) {
  // Means of M = 7 adjacent bins of many white-noise estimates: var = 2/ν_band.
  const double dt = 0.05;
  double sum = 0, sum2 = 0, n = 0, nu = 0;
  for (int rep = 0; rep < 40; ++rep) {
    const Spectrum s = welch(white(100 + rep, 20000, dt), 2000);
    nu = band_dof(s, 7);
    for (std::size_t j0 = 10; j0 + 7 < s.psd.size(); j0 += 7) {
      double m = 0;
      for (std::size_t j = j0; j < j0 + 7; ++j) m += s.psd[j] / (2 * dt);
      m /= 7;
      sum += m, sum2 += m * m, ++n;
    }
  }
  const double var = sum2 / n - (sum / n) * (sum / n);
  // ≈ 5400 band means (not quite independent across neighbouring bands): the variance to ±6% (2σ).
  EXPECT_NEAR(var / (2.0 / nu), 1.0, 0.12);
  std::printf("[figure] Welch band of 7 bins: var/(2/nu_band) = %.3f (nu_band = %.1f)\n", var / (2.0 / nu), nu);
}

TEST(Welch, Ar2SpectrumIsEstimatedWithoutBiasAndWithItsCoverage) {
  // x_k = a1 x_{k−1} + a2 x_{k−2} + ε_k: P(ω) = 2Δt/|1 − a1 e^{−iωΔt} − a2 e^{−2iωΔt}|².
  const double r = 0.97, theta = 2 * kPi / 40, a1 = 2 * r * std::cos(theta), a2 = -r * r, dt = 0.1;
  std::mt19937_64 eng(7);
  std::normal_distribution<double> eps(0.0, 1.0);
  TimeSeries z;
  z.dt = dt;
  double x1 = 0, x2 = 0;
  for (int k = 0; k < 300000 + 2000; ++k) {
    const double x = a1 * x1 + a2 * x2 + eps(eng);
    x2 = x1, x1 = x;
    if (k >= 2000) z.values.push_back(x);
  }
  const Spectrum s = welch(z, 1600);  // the resonance's width (1 − r)/Δt ≈ 0.3 rad/t_g spans 8 bins
  const auto truth = [&](double w) {
    const double c1 = std::cos(w * dt), s1 = std::sin(w * dt), c2 = std::cos(2 * w * dt), s2 = std::sin(2 * w * dt);
    const double re = 1 - a1 * c1 - a2 * c2, im = a1 * s1 + a2 * s2;
    return 2 * dt / (re * re + im * im);
  };
  // Over the whole band, and on the resonance ±3 widths: the Hann window's smoothing biases a
  // peak of 8 bins' width by < 1%; the sampling error of the mean over the peak's ~50 bins is ≈ 1.5%.
  const double wp = theta / dt;
  const Against all = against(s, 0.05, 15, truth), peak = against(s, wp - 0.9, wp + 0.9, truth);
  EXPECT_NEAR(all.mean, 1.0, 0.015);
  EXPECT_NEAR(peak.mean, 1.0, 0.05);
  EXPECT_NEAR(all.coverage, 0.95, 0.025);
  std::printf("[figure] Welch AR(2): mean ratio %.4f (peak %.4f), coverage %.3f over %zu bins\n", all.mean, peak.mean, all.coverage,
              all.bins);
}

TEST(Welch, DampedOscillatorSpectrumIsEstimatedWithoutBias) {
  // The LFO's picture: P(ω) = 4γω_n²/((ω_n² − ω²)² + γ²ω²) for unit variance (synthetic.hpp).
  const double wn = 0.4, gamma = 0.4 / 3, dt = 0.05 * 2 * kPi / kOmega;
  double mean = 0;
  Spectrum avg;
  std::vector<Spectrum> runs;
  for (std::size_t r = 0; r < kRuns; ++r) {
    TimeSeries z;
    z.dt = dt;
    z.values = lfo::test::damped_oscillator(40 + r, wn, gamma, dt, static_cast<std::size_t>(kPeriods / 0.05));
    runs.push_back(welch(z, welch_segment_length(z.values.size(), dt, wn, 20)));
  }
  avg = average(runs);
  EXPECT_NEAR(avg.dof, 4 * runs[0].dof, 1e-9);  // independent runs: ν adds
  const auto truth = [&](double w) { return 4 * gamma * wn * wn / (std::pow(wn * wn - w * w, 2) + gamma * gamma * w * w); };
  const Against a = against(avg, 0.04, 1.2, truth);
  mean = a.mean;
  // ~100 bins of ν ≈ 80: the mean ratio to ±1% (2σ ≈ 0.7%); the window's bias at Q = 3 with the
  // LFO at bin 32 is below that.
  EXPECT_NEAR(mean, 1.0, 0.02);
  EXPECT_NEAR(a.coverage, 0.95, 0.05);
}

TEST(Welch, SegmentLengthFollowsTheLfo) {
  const double dt = 0.05 * 2 * kPi / kOmega, w0 = 0.4;
  const double lfo = 2 * kPi / w0 / dt;  // samples per LFO period
  // A long record: 32 LFO periods, whole drive periods (20 samples).
  std::size_t L = welch_segment_length(10000000, dt, w0, 20);
  EXPECT_EQ(L % 20, 0u);
  EXPECT_NEAR(static_cast<double>(L) / lfo, 32, 0.1);
  // A record of 100 LFO periods: 100/4.5 = 22 periods a segment (8 segments).
  const auto K = static_cast<std::size_t>(100 * lfo);
  L = welch_segment_length(K, dt, w0, 20);
  EXPECT_NEAR(static_cast<double>(L) / lfo, 100 / 4.5, 0.1);
  // A short one: no less than 16 periods; shorter than that: the whole record.
  EXPECT_NEAR(static_cast<double>(welch_segment_length(static_cast<std::size_t>(40 * lfo), dt, w0, 20)) / lfo, 16, 0.1);
  EXPECT_EQ(welch_segment_length(static_cast<std::size_t>(10 * lfo), dt, w0, 0), static_cast<std::size_t>(10 * lfo));
  EXPECT_THROW(welch(white(1, 100, dt), 200), InputError);
  EXPECT_THROW(welch(white(1, 100, dt), 8), InputError);
}

TEST(PeakTest, FalsePositivesOnRedAndWhiteNoiseStayBelowTheLevel) {
  // No peak anywhere: red noise with its corner at the LFO's frequency (flat where an LFO would
  // stand, then falling) and white noise (flat over the whole window: the hardest null for a
  // peak picked from the data). The "peak" tested is picked from the same data as
  // analyse_ensemble picks it (the damped-oscillator fit's peak, else the argmax), and the Welch
  // segment follows it; the Bonferroni factor must keep the false positives at ≤ 1%. 100
  // ensembles of the main job's record each: 4 or more of the 200 has probability < 15% at a
  // true rate of 1%, and ≈ 0 is expected (Bonferroni is conservative).
  const double dt = 0.05 * 2 * kPi / kOmega;
  const auto K = static_cast<std::size_t>(kPeriods / 0.05);
  int positives = 0, tested = 0;
  for (int e = 0; e < 200; ++e) {
    std::vector<TimeSeries> runs(kRuns);
    std::vector<Spectrum> raw;
    for (std::size_t r = 0; r < kRuns; ++r) {
      runs[r].dt = dt;
      runs[r].values = e % 2 ? lfo::test::red_noise(1000 * e + r, 1 / 0.4, dt, K) : white(1000 * e + r, K, dt).values;
      raw.push_back(power_spectrum(runs[r]));
    }
    const LfoPeak pk = find_peak(average(raw), kOmega);
    const double w = pk.fit.ok ? pk.fit.peak : pk.omega0;
    std::vector<Spectrum> w_runs;
    for (const auto& z : runs) w_runs.push_back(welch(z, welch_segment_length(K, dt, w, 20)));
    const PeakTest t = test_peak(average(w_runs), w, kOmega);
    positives += !pk.at_window_edge && pk.fit.ok && t.resolved;
    tested += t.low_bins > 0;
  }
  EXPECT_GE(tested, 60);  // the statistic was computed (both bands held bins) in many: not vacuous
  EXPECT_LE(positives, 3);
  std::printf("[figure] peak test on red and white noise: %d of 200 ensembles (4 x 10000 T) called resolved, %d tested\n", positives,
              tested);
}

TEST(PeakTest, AQ3OscillatorIsResolvedAtTheMainJobsRecordAndOneRunOf10000T) {
  // P(ω_peak)/P(0) = Q²/(1 − 1/4Q²) ≈ 9.3 at Q = 3: the ensemble resolves it every time, and so
  // does one run of 10000 T (ν ≈ 21 per bin). Shorter single runs have less power (measured:
  // 3/20 at 2000 T, 16/20 at 4000 T: the test's ν falls with the record, never its level); a run
  // of 600 T (11 LFO periods) has no low band at all, and says why.
  const double wn = 0.4, gamma = wn / 3;
  int ensembles = 0, singles = 0, singles_4000 = 0, singles_2000 = 0;
  for (int e = 0; e < 20; ++e) {
    std::vector<RunData> runs;
    for (std::size_t r = 0; r < kRuns; ++r) runs.push_back(lfo::test::synthetic_run(500 * e + r, wn, gamma, kPeriods, kOmega));
    std::vector<const RunData*> p;
    for (const auto& r : runs) p.push_back(&r);
    ensembles += analyse_ensemble(p, quick()).lfo_resolved;
    singles += analyse_ensemble({p.front()}, quick()).lfo_resolved;
    const RunData shorter = lfo::test::synthetic_run(3 + e, wn, gamma, 4000, kOmega);
    singles_4000 += analyse_ensemble({&shorter}, quick()).lfo_resolved;
    const RunData shortest = lfo::test::synthetic_run(3 + e, wn, gamma, 2000, kOmega);
    singles_2000 += analyse_ensemble({&shortest}, quick()).lfo_resolved;
  }
  EXPECT_EQ(ensembles, 20);
  EXPECT_GE(singles, 19);
  EXPECT_GE(singles_4000, 10);
  EXPECT_LE(singles_2000, singles_4000);  // less power on a shorter record, never a lower level
  const RunData short_run = lfo::test::synthetic_run(3, wn, gamma, 600, kOmega);
  const EnsembleAnalysis s = analyse_ensemble({&short_run}, quick());
  EXPECT_FALSE(s.lfo_resolved);
  EXPECT_EQ(s.peak_test.low_bins, 0u);
  EXPECT_NE(s.peak_test.why.find("LFO periods"), std::string::npos) << s.peak_test.why;
  std::printf("[figure] peak test on a Q = 3 oscillator: %d/20 ensembles (4 x 10000 T), %d/20 single runs of 10000 T, %d/20 of "
              "4000 T, %d/20 of 2000 T resolved\n",
              ensembles, singles, singles_4000, singles_2000);
}

TEST(LfoFitT12, OneRunsBlockErrorsCoverTheTruth) {
  // One run of 20000 T of the Q = 3.3 oscillator (ω_n = 0.5, γ = 0.15), 40 realisations: its
  // error from 4 blocks (jackknife, 3 dof: t = 3.18 for 95%) must hold the true peak about 95%
  // of the time. 40 trials: ≥ 33 has probability > 97% at a true 95%, and fails a true 80%.
  const double wn = 0.5, gamma = 0.15, peak = std::sqrt(wn * wn - 0.5 * gamma * gamma);
  EnsembleOptions o = quick();
  o.error_blocks = 4;
  int cover = 0, with_error = 0;
  for (int e = 0; e < 40; ++e) {
    const RunData r = lfo::test::synthetic_run(9000 + e, wn, gamma, 20000);
    const EnsembleAnalysis a = analyse_ensemble({&r}, o);
    EXPECT_EQ(a.error_source, "blocks");
    const Quantity& q = a.at("omega0_fit");
    if (!q.error) continue;
    ++with_error;
    cover += std::fabs(q.value - peak) <= 3.18 * *q.error;
    EXPECT_FALSE(a.at("h_cushion").error.has_value());  // the profile is not split: no error, never a zero
  }
  EXPECT_EQ(with_error, 40);
  EXPECT_GE(cover, 33);
  std::printf("[figure] T12 one run of 20000 T: 4-block 95%% intervals hold the true peak in %d/40\n", cover);
}
