#include "lfo/model/spectrum.hpp"

#include <fftw3.h>
#include <gsl/gsl_blas.h>
#include <gsl/gsl_errno.h>
#include <gsl/gsl_multifit_nlinear.h>
#include <gsl/gsl_vector.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <numbers>
#include <string>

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
  if (spectra.empty()) throw InputError("no spectra to average");
  Spectrum a = spectra[0];
  for (std::size_t r = 1; r < spectra.size(); ++r) {
    if (spectra[r].length != a.length || std::fabs(spectra[r].dt - a.dt) > 1e-12 * a.dt)
      throw InputError("spectra to average differ in length or sampling interval");
    for (std::size_t j = 0; j < a.psd.size(); ++j) a.psd[j] += spectra[r].psd[j];
  }
  for (double& p : a.psd) p /= static_cast<double>(spectra.size());
  return a;
}

Smoothed log_bin(const Spectrum& s, double omega_drive, int bins_per_decade, int min_points, int exclude_bins) {
  Smoothed out;
  if (s.omega.empty()) return out;
  const double dw = s.domega();
  auto excluded = [&](std::size_t j) {
    if (omega_drive <= 0) return false;
    const double n = std::round(s.omega[j] / omega_drive);
    return n >= 1 && std::fabs(s.omega[j] - n * omega_drive) <= (exclude_bins + 0.5) * dw;
  };
  const double lw0 = std::log10(s.omega.front());
  double sum_w = 0, sum_p = 0;
  int count = 0;
  long current = 0;
  auto flush = [&] {
    if (count == 0) return;
    out.omega.push_back(sum_w / count);
    out.psd.push_back(sum_p / count);
    sum_w = sum_p = 0;
    count = 0;
  };
  for (std::size_t j = 0; j < s.omega.size(); ++j) {
    const long bin = static_cast<long>(std::floor((std::log10(s.omega[j]) - lw0) * bins_per_decade));
    if (bin != current) {
      if (count >= min_points) flush();  // a bin with too few DFT bins merges with the next
      current = bin;
    }
    if (excluded(j)) continue;
    sum_w += s.omega[j], sum_p += s.psd[j], ++count;
  }
  flush();
  return out;
}

namespace {

// Damped-oscillator spectrum fitted in log space: r = log P_model − log P_data, parameters
// x = (log P_L, log ω_n, log γ).
struct FitData {
  const std::vector<double>* w;
  const std::vector<double>* p;
};

int residuals(const gsl_vector* x, void* data, gsl_vector* f) {
  const auto* d = static_cast<FitData*>(data);
  const double PL = std::exp(gsl_vector_get(x, 0)), wn = std::exp(gsl_vector_get(x, 1)), g = std::exp(gsl_vector_get(x, 2));
  for (std::size_t i = 0; i < d->w->size(); ++i) {
    const double w = (*d->w)[i];
    const double model = PL * wn * wn * wn * wn / ((wn * wn - w * w) * (wn * wn - w * w) + g * g * w * w);
    gsl_vector_set(f, i, std::log(model) - std::log((*d->p)[i]));
  }
  return GSL_SUCCESS;
}

void fit_oscillator(const std::vector<double>& w, const std::vector<double>& p, double w0_guess, double low, LfoPeak& out) {
  if (w.size() < 4) return;
  gsl_set_error_handler_off();  // GSL's default handler aborts; every status is checked here
  FitData data{&w, &p};
  gsl_multifit_nlinear_fdf fdf;
  fdf.f = residuals;
  fdf.df = nullptr;  // finite-difference Jacobian
  fdf.fvv = nullptr;
  fdf.n = w.size();
  fdf.p = 3;
  fdf.params = &data;
  gsl_multifit_nlinear_parameters params = gsl_multifit_nlinear_default_parameters();
  std::unique_ptr<gsl_multifit_nlinear_workspace, decltype(&gsl_multifit_nlinear_free)> ws(
      gsl_multifit_nlinear_alloc(gsl_multifit_nlinear_trust, &params, fdf.n, fdf.p), &gsl_multifit_nlinear_free);
  if (!ws) return;
  std::unique_ptr<gsl_vector, decltype(&gsl_vector_free)> x(gsl_vector_alloc(3), &gsl_vector_free);
  gsl_vector_set(x.get(), 0, std::log(std::max(low, 1e-300)));
  gsl_vector_set(x.get(), 1, std::log(w0_guess));
  gsl_vector_set(x.get(), 2, std::log(0.5 * w0_guess));
  if (gsl_multifit_nlinear_init(x.get(), &fdf, ws.get()) != GSL_SUCCESS) return;
  int info = 0;
  const int status = gsl_multifit_nlinear_driver(200, 1e-10, 1e-10, 1e-10, nullptr, nullptr, &info, ws.get());
  const gsl_vector* sol = gsl_multifit_nlinear_position(ws.get());
  out.fit_PL = std::exp(gsl_vector_get(sol, 0));
  out.fit_omega_n = std::exp(gsl_vector_get(sol, 1));
  out.fit_gamma = std::exp(gsl_vector_get(sol, 2));
  const double arg = out.fit_omega_n * out.fit_omega_n - 0.5 * out.fit_gamma * out.fit_gamma;
  out.fit_peak = arg > 0 ? std::sqrt(arg) : 0.0;
  out.fit_ok = status == GSL_SUCCESS && arg > 0 && std::isfinite(out.fit_peak);
}

}  // namespace

LfoPeak find_peak(const Spectrum& s, double omega_drive, int bins_per_decade) {
  if (!(omega_drive > 0)) throw InputError("drive frequency omega must be > 0 to place the LFO window");
  const Smoothed sm = log_bin(s, omega_drive, bins_per_decade);
  const double lo = 10 * s.domega(), hi = 0.5 * omega_drive;
  LfoPeak peak;
  std::size_t best = sm.omega.size();
  for (std::size_t i = 0; i < sm.omega.size(); ++i)
    if (sm.omega[i] >= lo && sm.omega[i] <= hi && (best == sm.omega.size() || sm.psd[i] > sm.psd[best])) best = i;
  if (best == sm.omega.size())
    throw InputError("no spectrum point in the LFO window [10 Δω, ω/2]: the series is too short for this drive");
  peak.omega0 = sm.omega[best];
  peak.peak_psd = sm.psd[best];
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
  std::vector<double> fw, fp;
  for (std::size_t i = 0; i < sm.omega.size(); ++i)
    if (sm.omega[i] >= lo && sm.omega[i] <= hi && sm.psd[i] > 0) fw.push_back(sm.omega[i]), fp.push_back(sm.psd[i]);
  fit_oscillator(fw, fp, peak.omega0, peak.low_psd > 0 ? peak.low_psd : peak.peak_psd, peak);  // NaN > 0 is false
  return peak;
}

}  // namespace lfo::model
