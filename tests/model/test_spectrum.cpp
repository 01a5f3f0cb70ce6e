// validation.md T12: the spectrum pipeline on a synthetic AR(2) series with a drive line.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "lfo/model/models.hpp"
#include "lfo/model/spectrum.hpp"

using namespace lfo::model;

namespace {
constexpr double kPi = std::numbers::pi;

/// x_k = 2r cosθ x_{k−1} − r² x_{k−2} + ε_k + B sin(2πk/20), unit Gaussian noise.
TimeSeries ar2(std::uint64_t seed, double r, double theta, double B, std::size_t K, double dt) {
  std::mt19937_64 eng(seed);
  std::normal_distribution<double> eps(0.0, 1.0);
  TimeSeries s;
  s.dt = dt;
  s.values.resize(K);
  double x1 = 0, x2 = 0;
  for (std::size_t k = 0; k < K + 5000; ++k) {  // 5000 samples of warm-up (≈ 10 correlation times)
    const double x = 2 * r * std::cos(theta) * x1 - r * r * x2 + eps(eng);
    x2 = x1, x1 = x;
    if (k >= 5000) s.values[k - 5000] = x + B * std::sin(2 * kPi * static_cast<double>(k - 5000) / 20);
  }
  return s;
}
}  // namespace

TEST(SpectrumT12, Ar2PeakIntensityAndAmplitude) {
  const double r = 0.998, theta = 2 * kPi / 1000, omega = 1.0, dt = 0.05 * 2 * kPi / omega;
  const double var = (1 + r * r) / ((1 - r * r) * (std::pow(1 + r * r, 2) - 4 * r * r * std::cos(theta) * std::cos(theta)));
  const double B = 0.3 * std::sqrt(var);
  const double Omega_p = std::acos((1 + r * r) * std::cos(theta) / (2 * r));  // rad per sample
  const double omega0 = Omega_p / dt;                                           // = 0.018958 ω
  EXPECT_NEAR(omega0 / omega, 0.018958, 1e-5);
  std::vector<Spectrum> spectra;
  double a0 = 0;
  for (int run = 0; run < 10; ++run) {
    const TimeSeries s = ar2(100 + run, r, theta, B, 400000, dt);
    spectra.push_back(power_spectrum(s));
    a0 += population_std(s.values) / 10;
  }
  const Spectrum avg = average(spectra);
  const LfoPeak p = find_peak(avg, omega);
  // Within one log bin (10^(1/30) − 1 ≈ 8%) of the analytic peak; the damped-oscillator fit
  // within 3% (validation.md T12).
  EXPECT_NEAR(p.omega0 / omega0, 1.0, 0.08);
  ASSERT_TRUE(p.fit_ok);
  EXPECT_NEAR(p.fit_peak / omega0, 1.0, 0.03);
  // I0 = 1.99 ± 10% (the recipe on the exact spectrum gives 1.93); a plateau below the peak.
  EXPECT_NEAR(p.I0, 1.99, 0.199);
  EXPECT_TRUE(p.plateau_ok);
  // The drive line at j = K/20 is excluded from the smoothing: no smoothed point within ±3 bins.
  const Smoothed sm = log_bin(avg, omega);
  for (double w : sm.omega) EXPECT_GT(std::fabs(w - omega), 0.5 * avg.domega()) << w;
  // A0 = sqrt(Var + B²/2) within 5% (mean over the 10 series).
  EXPECT_NEAR(a0 / std::sqrt(var + B * B / 2), 1.0, 0.05);
  std::printf("[figure] T12: omega0/omega=%.6f (0.018958) fit=%.6f I0=%.4f A0/analytic=%.4f\n", p.omega0 / omega,
              p.fit_peak / omega, p.I0, a0 / std::sqrt(var + B * B / 2));
}

TEST(Spectrum, ParsevalAndFrequencyGrid) {
  // One-sided PSD: Σ_j P_j Δω/(2π) = variance (Parseval), up to the missing Nyquist term (~1/K).
  TimeSeries s;
  s.dt = 0.1;
  std::mt19937_64 eng(7);
  std::normal_distribution<double> n(0, 2);
  for (int k = 0; k < 4096; ++k) s.values.push_back(n(eng));
  const Spectrum p = power_spectrum(s);
  double integral = 0;
  for (double v : p.psd) integral += v * p.domega() / (2 * kPi);
  EXPECT_NEAR(integral / population_std(s.values) / population_std(s.values), 1.0, 2e-3);
  EXPECT_NEAR(p.omega[0], 2 * kPi / (4096 * 0.1), 1e-12);
  EXPECT_EQ(p.omega.size(), 2047u);
}

TEST(Spectrum, BadSeriesIsRefused) {
  TimeSeries s;
  s.values = {1, 2, 3};
  EXPECT_THROW(power_spectrum(s), InputError);
  s.values.assign(100, 1.0);
  s.values[50] = NAN;
  try {
    power_spectrum(s);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("value 50 is not finite"), std::string::npos);
  }
}
