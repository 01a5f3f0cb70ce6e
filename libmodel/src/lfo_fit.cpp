#include "lfo/model/lfo_fit.hpp"

#include <fftw3.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <numbers>
#include <string>

#include "least_squares.hpp"
#include "lfo/model/models.hpp"

namespace lfo::model {

OscillatorFit fit_oscillator_spectrum(const Spectrum& s, double omega_drive, const OscillatorFitOptions& opt) {
  const LfoWindow win = lfo_window(s, omega_drive);
  const Smoothed sm = log_bin(s, omega_drive);
  const std::size_t best = window_argmax(sm, win);
  OscillatorFit fit;
  // The peak region: walk out from the maximum while the smoothed PSD stays ≥ fraction × max;
  // the first point below it on either side (or the window's edge) bounds the fit.
  const double floor_psd = opt.window_fraction * sm.psd[best];
  std::size_t left = best, right = best;
  while (left > 0 && sm.omega[left - 1] >= win.lo && sm.psd[left] >= floor_psd) --left;
  while (right + 1 < sm.omega.size() && sm.omega[right + 1] <= win.hi && sm.psd[right] >= floor_psd) ++right;
  fit.window_lo = std::max(win.lo, sm.omega[left]);
  fit.window_hi = std::min(win.hi, sm.omega[right]);
  // A short series' smoothed spectrum is noisy and its peak region can hold a handful of bins:
  // then the fit takes at least an octave on either side of the maximum.
  const double resolved = 30 * s.domega();
  if (fit.window_hi - fit.window_lo < resolved) {
    fit.window_lo = std::max(win.lo, std::min(fit.window_lo, 0.5 * sm.omega[best]));
    fit.window_hi = std::min(win.hi, std::max(fit.window_hi, 2.0 * sm.omega[best]));
  }
  std::vector<double> w, logp;
  for (std::size_t j = 0; j < s.omega.size(); ++j)
    if (s.omega[j] >= fit.window_lo && s.omega[j] <= fit.window_hi && s.psd[j] > 0 && !near_drive_line(s, j, omega_drive))
      w.push_back(s.omega[j]), logp.push_back(std::log(s.psd[j]));
  fit.points = w.size();
  if (w.size() < 4) return fit;
  // x = (log P_L, log ω_n, log γ): positive by construction.
  const double wp = sm.omega[best], g0 = 0.5 * wp;
  const detail::Residuals r = [&](const double* x, double* out) {
    const double PL = std::exp(x[0]), wn = std::exp(x[1]), g = std::exp(x[2]);
    for (std::size_t i = 0; i < w.size(); ++i) {
      const double d = wn * wn - w[i] * w[i];
      out[i] = std::log(PL * wn * wn * wn * wn / (d * d + g * g * w[i] * w[i])) - logp[i];
    }
  };
  const auto res = detail::least_squares(w.size(), {std::log(sm.psd[best] * g0 * g0 / (wp * wp)), std::log(wp), std::log(g0)}, r);
  fit.PL = std::exp(res.x[0]), fit.omega_n = std::exp(res.x[1]), fit.gamma = std::exp(res.x[2]);
  const double arg = fit.omega_n * fit.omega_n - 0.5 * fit.gamma * fit.gamma;
  fit.peak = arg > 0 ? std::sqrt(arg) : 0.0;
  fit.Q = fit.omega_n / fit.gamma;
  // A peak outside the fitted range is an extrapolation, not a fit of the peak.
  fit.ok = res.converged && arg > 0 && std::isfinite(fit.peak) && fit.peak >= fit.window_lo && fit.peak <= fit.window_hi;
  return fit;
}

Autocovariance autocovariance(const TimeSeries& z, double omega_cut, std::size_t max_lag) {
  const std::size_t K = z.values.size();
  if (K < 16) throw InputError("series has " + std::to_string(K) + " samples: allowed ≥ 16");
  if (max_lag >= K) throw InputError("autocovariance: max_lag must be < the series length " + std::to_string(K));
  const double m = mean(z.values);
  const std::size_t M = 2 * K;  // zero padding: the circular correlation equals the linear one
  struct Free {
    void operator()(void* p) const { fftw_free(p); }
  };
  std::unique_ptr<double, Free> buf(static_cast<double*>(fftw_malloc(sizeof(double) * M)));
  std::unique_ptr<fftw_complex, Free> spec(static_cast<fftw_complex*>(fftw_malloc(sizeof(fftw_complex) * (M / 2 + 1))));
  if (!buf || !spec) throw std::bad_alloc();
  using Plan = std::unique_ptr<std::remove_pointer_t<fftw_plan>, decltype(&fftw_destroy_plan)>;
  const Plan fwd(fftw_plan_dft_r2c_1d(static_cast<int>(M), buf.get(), spec.get(), FFTW_ESTIMATE), &fftw_destroy_plan);
  const Plan bwd(fftw_plan_dft_c2r_1d(static_cast<int>(M), spec.get(), buf.get(), FFTW_ESTIMATE), &fftw_destroy_plan);
  if (!fwd || !bwd) throw std::runtime_error("FFTW: cannot make a plan for length " + std::to_string(M));
  for (std::size_t k = 0; k < M; ++k) buf.get()[k] = k < K ? z.values[k] - m : 0.0;
  fftw_execute(fwd.get());
  for (std::size_t j = 0; j <= M / 2; ++j) {
    const double wj = 2.0 * std::numbers::pi * static_cast<double>(j) / (static_cast<double>(M) * z.dt);
    double& re = spec.get()[j][0];
    double& im = spec.get()[j][1];
    re = (omega_cut > 0 && wj >= omega_cut) ? 0.0 : re * re + im * im;
    im = 0.0;
  }
  fftw_execute(bwd.get());  // M Σ_n x_n x_{n+k}
  Autocovariance a;
  a.dt = z.dt;
  a.c.resize(max_lag + 1);
  for (std::size_t k = 0; k <= max_lag; ++k) a.c[k] = buf.get()[k] / (static_cast<double>(M) * static_cast<double>(K - k));
  return a;
}

Autocovariance average(const std::vector<const Autocovariance*>& a) {
  if (a.empty()) throw InputError("no autocovariances to average");
  Autocovariance out = *a.front();
  for (std::size_t r = 1; r < a.size(); ++r) {
    if (a[r]->c.size() != out.c.size() || std::fabs(a[r]->dt - out.dt) > 1e-12 * out.dt)
      throw InputError("autocovariances to average differ in lags or lag step");
    for (std::size_t k = 0; k < out.c.size(); ++k) out.c[k] += a[r]->c[k];
  }
  for (double& v : out.c) v /= static_cast<double>(a.size());
  return out;
}

AcfFit fit_autocorrelation(const Autocovariance& a, double omega_guess, double tau_guess, double lag_taus, double min_periods) {
  AcfFit fit;
  if (a.c.size() < 8 || !(a.c[0] > 0) || !(omega_guess > 0) || !(tau_guess > 0)) return fit;
  const double reach = std::max(lag_taus * tau_guess, min_periods * 2.0 * std::numbers::pi / omega_guess);
  const std::size_t L = std::min(a.c.size() - 1, static_cast<std::size_t>(std::ceil(reach / a.dt)));
  if (L < 4) return fit;
  fit.max_lag = static_cast<double>(L) * a.dt;
  // x = (a, log τ, log ω).
  const detail::Residuals r = [&](const double* x, double* out) {
    const double tau = std::exp(x[1]), w = std::exp(x[2]);
    for (std::size_t k = 1; k <= L; ++k) {
      const double t = static_cast<double>(k) * a.dt;
      out[k - 1] = x[0] * std::exp(-t / tau) * (std::cos(w * t) + std::sin(w * t) / (w * tau)) - a.c[k] / a.c[0];
    }
  };
  const auto res = detail::least_squares(L, {1.0, std::log(tau_guess), std::log(omega_guess)}, r);
  fit.amplitude = res.x[0], fit.tau = std::exp(res.x[1]), fit.omega = std::exp(res.x[2]);
  fit.Q = 0.5 * fit.tau * std::sqrt(fit.omega * fit.omega + 1.0 / (fit.tau * fit.tau));
  // A decay far beyond the fitted lags (a pure cosine) or a frequency far from the guess is no
  // fit of the LFO's correlation.
  fit.ok = res.converged && fit.amplitude > 0 && std::isfinite(fit.Q) && fit.tau < 10 * fit.max_lag &&
           fit.omega > 0.2 * omega_guess && fit.omega < 5 * omega_guess;
  return fit;
}

}  // namespace lfo::model
