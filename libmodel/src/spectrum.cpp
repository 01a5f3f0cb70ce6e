#include "lfo/model/spectrum.hpp"

#include <fftw3.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <numbers>
#include <string>

#include "lfo/model/lfo_fit.hpp"
#include "lfo/model/models.hpp"

namespace lfo::model {

double mean(const std::vector<double>& x) {
  if (x.empty()) throw InputError("mean of an empty series");
  double s = 0;
  for (double v : x) s += v;
  return s / static_cast<double>(x.size());
}

double population_std(const std::vector<double>& x) {
  const double m = mean(x);
  double s = 0;
  for (double v : x) s += (v - m) * (v - m);
  return std::sqrt(s / static_cast<double>(x.size()));
}

Spectrum power_spectrum(const TimeSeries& z) {
  const std::size_t K = z.values.size();
  if (K < 16) throw InputError("series has " + std::to_string(K) + " samples: allowed ≥ 16");
  if (!(z.dt > 0) || !std::isfinite(z.dt)) throw InputError("sampling interval dt must be finite and > 0");
  for (std::size_t k = 0; k < K; ++k)
    if (!std::isfinite(z.values[k])) throw InputError("series value " + std::to_string(k) + " is not finite (NaN or inf)");
  const double m = mean(z.values);
  // FFTW r2c with RAII for the buffers and the plan.
  struct Free {
    void operator()(void* p) const { fftw_free(p); }
  };
  std::unique_ptr<double, Free> in(static_cast<double*>(fftw_malloc(sizeof(double) * K)));
  std::unique_ptr<fftw_complex, Free> out(static_cast<fftw_complex*>(fftw_malloc(sizeof(fftw_complex) * (K / 2 + 1))));
  if (!in || !out) throw std::bad_alloc();
  const std::unique_ptr<std::remove_pointer_t<fftw_plan>, decltype(&fftw_destroy_plan)> plan(
      fftw_plan_dft_r2c_1d(static_cast<int>(K), in.get(), out.get(), FFTW_ESTIMATE), &fftw_destroy_plan);
  if (!plan) throw std::runtime_error("FFTW: cannot make a plan for length " + std::to_string(K));
  for (std::size_t k = 0; k < K; ++k) in.get()[k] = z.values[k] - m;
  fftw_execute(plan.get());
  Spectrum s;
  s.length = K;
  s.dt = z.dt;
  const double norm = 2.0 * z.dt / static_cast<double>(K);
  for (std::size_t j = 1; 2 * j < K; ++j) {
    const double re = out.get()[j][0], im = out.get()[j][1];
    s.omega.push_back(2.0 * std::numbers::pi * static_cast<double>(j) / (static_cast<double>(K) * z.dt));
    s.psd.push_back(norm * (re * re + im * im));
  }
  return s;
}

Spectrum average(const std::vector<Spectrum>& spectra) {
  std::vector<const Spectrum*> p;
  for (const auto& s : spectra) p.push_back(&s);
  return average(p);
}

Spectrum average(const std::vector<const Spectrum*>& spectra) {
  if (spectra.empty()) throw InputError("no spectra to average");
  Spectrum a = *spectra[0];
  for (std::size_t r = 1; r < spectra.size(); ++r) {
    if (spectra[r]->length != a.length || std::fabs(spectra[r]->dt - a.dt) > 1e-12 * a.dt)
      throw InputError("spectra to average differ in length or sampling interval");
    for (std::size_t j = 0; j < a.psd.size(); ++j) a.psd[j] += spectra[r]->psd[j];
  }
  for (double& p : a.psd) p /= static_cast<double>(spectra.size());
  return a;
}

bool near_drive_line(const Spectrum& s, std::size_t j, double omega_drive, int exclude_bins) {
  if (omega_drive <= 0) return false;
  const double n = std::round(s.omega[j] / omega_drive);
  return n >= 1 && std::fabs(s.omega[j] - n * omega_drive) <= (exclude_bins + 0.5) * s.domega();
}

Smoothed log_bin(const Spectrum& s, double omega_drive, int bins_per_decade, int min_points, int exclude_bins) {
  Smoothed out;
  if (s.omega.empty()) return out;
  const double lw0 = std::log10(s.omega.front());
  double sum_w = 0, sum_p = 0, first = 0, last = 0;
  int count = 0;
  long current = 0;
  auto flush = [&] {
    if (count == 0) return;
    out.omega.push_back(sum_w / count);
    out.psd.push_back(sum_p / count);
    out.lo.push_back(first);
    out.hi.push_back(last);
    sum_w = sum_p = 0;
    count = 0;
  };
  for (std::size_t j = 0; j < s.omega.size(); ++j) {
    const long bin = static_cast<long>(std::floor((std::log10(s.omega[j]) - lw0) * bins_per_decade));
    if (bin != current) {
      if (count >= min_points) flush();  // a bin with too few DFT bins merges with the next
      current = bin;
    }
    if (near_drive_line(s, j, omega_drive, exclude_bins)) continue;
    if (count == 0) first = s.omega[j];
    last = s.omega[j];
    sum_w += s.omega[j], sum_p += s.psd[j], ++count;
  }
  flush();
  return out;
}

LfoWindow lfo_window(const Spectrum& s, double omega_drive) {
  if (!(omega_drive > 0)) throw InputError("drive frequency omega must be > 0 to place the LFO window");
  return {10 * s.domega(), 0.5 * omega_drive};  // physics.md §6.2
}

std::size_t window_argmax(const Smoothed& sm, const LfoWindow& w) {
  std::size_t best = sm.omega.size();
  for (std::size_t i = 0; i < sm.omega.size(); ++i)
    if (sm.omega[i] >= w.lo && sm.omega[i] <= w.hi && (best == sm.omega.size() || sm.psd[i] > sm.psd[best])) best = i;
  if (best == sm.omega.size())
    throw InputError("no spectrum point in the LFO window [10 Δω, ω/2]: the series is too short for this drive");
  return best;
}

LfoPeak find_peak(const Spectrum& s, double omega_drive, int bins_per_decade, const OscillatorFitOptions& fit_options) {
  const LfoWindow win = lfo_window(s, omega_drive);
  const Smoothed sm = log_bin(s, omega_drive, bins_per_decade);
  const double lo = win.lo;
  LfoPeak peak;
  const std::size_t best = window_argmax(sm, win);
  peak.omega0 = sm.omega[best];
  peak.peak_psd = sm.psd[best];
  peak.bin_lo = sm.lo[best];
  peak.bin_hi = sm.hi[best];
  peak.at_window_edge = true;
  for (std::size_t i = 0; i < best; ++i)
    if (sm.omega[i] >= win.lo) peak.at_window_edge = false;
  // Low-frequency plateau [10 Δω, ω₀/5] (physics.md §6.3) with its log-log slope.
  double sum = 0, n = 0, sx = 0, sy = 0, sxx = 0, sxy = 0;
  for (std::size_t i = 0; i < sm.omega.size(); ++i)
    if (sm.omega[i] >= lo && sm.omega[i] <= peak.omega0 / 5) {
      sum += sm.psd[i], n += 1;
      const double x = std::log10(sm.omega[i]), y = std::log10(sm.psd[i]);
      sx += x, sy += y, sxx += x * x, sxy += x * y;
    }
  peak.low_psd = peak.I0 = peak.I0_log = peak.plateau_slope = std::numeric_limits<double>::quiet_NaN();
  if (n >= 1) {
    peak.low_psd = sum / n;
    peak.I0 = peak.peak_psd / peak.low_psd - 1;
    peak.I0_log = std::log10(peak.peak_psd / peak.low_psd);
  }
  if (n >= 2) {
    peak.plateau_slope = (n * sxy - sx * sy) / (n * sxx - sx * sx);
    peak.plateau_ok = std::fabs(peak.plateau_slope) < 0.3;
  }
  const OscillatorFit fit = fit_oscillator_spectrum(s, omega_drive, fit_options);
  peak.fit = fit;
  peak.fit_omega_n = fit.omega_n, peak.fit_gamma = fit.gamma, peak.fit_PL = fit.PL;
  peak.fit_peak = fit.peak;
  peak.fit_ok = fit.ok;
  return peak;
}

}  // namespace lfo::model
