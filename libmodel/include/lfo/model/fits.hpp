// Power-law fits y = a x^b (e.g. ω₀(S), A₀(S)) by least squares in log–log, with confidence
// intervals (GSL). The fit says nothing about units: state the unit of ω₀ (rad/t_g or per
// drive period) next to its exponent.
#pragma once

#include <vector>

namespace lfo::model {

struct PowerLaw {
  double a = 0, b = 0;           ///< y = a x^b
  double b_low = 0, b_high = 0;  ///< confidence interval of the exponent
  double a_low = 0, a_high = 0;  ///< confidence interval of the prefactor
  double r2 = 0;                 ///< coefficient of determination in log–log
  double level = 0.95;
  std::size_t points = 0;
};

/// Fits y = a x^b to points with x, y > 0; optional `sigma_y` weights (standard errors of y).
/// Throws InputError for fewer than 3 points or non-positive values.
PowerLaw fit_power_law(const std::vector<double>& x, const std::vector<double>& y, const std::vector<double>& sigma_y = {},
                       double level = 0.95);

}  // namespace lfo::model
