#include "lfo/model/fits.hpp"

#include <gsl/gsl_cdf.h>
#include <gsl/gsl_fit.h>

#include <cmath>
#include <string>

#include "lfo/model/models.hpp"

namespace lfo::model {

PowerLaw fit_power_law(const std::vector<double>& x, const std::vector<double>& y, const std::vector<double>& sigma_y,
                       double level) {
  const std::size_t n = x.size();
  if (n < 3 || y.size() != n) throw InputError("a power-law fit needs ≥ 3 points (x, y) of equal count");
  if (!sigma_y.empty() && sigma_y.size() != n) throw InputError("sigma_y must have one entry per point");
  std::vector<double> lx(n), ly(n), w(n, 1.0);
  for (std::size_t i = 0; i < n; ++i) {
    if (!(x[i] > 0) || !(y[i] > 0) || !std::isfinite(x[i]) || !std::isfinite(y[i]))
      throw InputError("power-law fit: point " + std::to_string(i) + " is not positive and finite");
    lx[i] = std::log(x[i]), ly[i] = std::log(y[i]);
    if (!sigma_y.empty()) {
      const double s = sigma_y[i] / y[i];  // error of log y
      if (!(s > 0)) throw InputError("power-law fit: sigma_y must be > 0");
      w[i] = 1.0 / (s * s);
    }
  }
  double c0, c1, cov00, cov01, cov11, chisq;
  gsl_fit_wlinear(lx.data(), 1, w.data(), 1, ly.data(), 1, n, &c0, &c1, &cov00, &cov01, &cov11, &chisq);
  // Unweighted: GSL's covariance assumes unit errors; scale by the residual variance.
  const double dof = static_cast<double>(n - 2);
  const double scale = sigma_y.empty() ? chisq / dof : 1.0;
  const double t = gsl_cdf_tdist_Pinv(0.5 + 0.5 * level, dof);
  PowerLaw p;
  p.a = std::exp(c0), p.b = c1, p.points = n, p.level = level;
  const double sb = std::sqrt(cov11 * scale), sa = std::sqrt(cov00 * scale);
  p.b_low = c1 - t * sb, p.b_high = c1 + t * sb;
  p.a_low = std::exp(c0 - t * sa), p.a_high = std::exp(c0 + t * sa);
  double my = 0;
  for (double v : ly) my += v;
  my /= static_cast<double>(n);
  double ss = 0, sr = 0;
  for (std::size_t i = 0; i < n; ++i) ss += (ly[i] - my) * (ly[i] - my), sr += std::pow(ly[i] - c0 - c1 * lx[i], 2);
  p.r2 = ss > 0 ? 1 - sr / ss : 1.0;
  return p;
}

}  // namespace lfo::model
