// Nonlinear least squares (GSL trust region, finite-difference Jacobian) behind one small
// interface: the spectral fit, the autocorrelation fit. Internal to libmodel.
#pragma once

#include <cstddef>
#include <functional>
#include <vector>

namespace lfo::model::detail {

/// r(x, out): fills out[0 … n−1] with the residuals at parameters x[0 … p−1].
using Residuals = std::function<void(const double* x, double* out)>;

struct LeastSquaresResult {
  std::vector<double> x;  ///< the parameters at the end
  bool converged = false; ///< the driver reported success and every parameter is finite
};

/// Minimises Σ r² from x0 over n residuals (n ≥ p); at most `max_iter` iterations.
LeastSquaresResult least_squares(std::size_t n, std::vector<double> x0, const Residuals& r, std::size_t max_iter = 200);

}  // namespace lfo::model::detail
