#include "least_squares.hpp"

#include <gsl/gsl_errno.h>
#include <gsl/gsl_multifit_nlinear.h>
#include <gsl/gsl_vector.h>

#include <cmath>
#include <memory>

namespace lfo::model::detail {
namespace {

int residuals(const gsl_vector* x, void* data, gsl_vector* f) {
  const auto* r = static_cast<const Residuals*>(data);
  // Copies: GSL may hand over strided views (the finite-difference Jacobian does).
  std::vector<double> xs(x->size), fs(f->size);
  for (std::size_t i = 0; i < x->size; ++i) xs[i] = gsl_vector_get(x, i);
  (*r)(xs.data(), fs.data());
  for (std::size_t i = 0; i < f->size; ++i) {
    if (!std::isfinite(fs[i])) return GSL_EDOM;  // the trust region shrinks the step
    gsl_vector_set(f, i, fs[i]);
  }
  return GSL_SUCCESS;
}

}  // namespace

LeastSquaresResult least_squares(std::size_t n, std::vector<double> x0, const Residuals& r, std::size_t max_iter) {
  LeastSquaresResult out;
  out.x = x0;
  const std::size_t p = x0.size();
  if (n < p || p == 0) return out;
  gsl_set_error_handler_off();  // GSL's default handler aborts; every status is checked here
  gsl_multifit_nlinear_fdf fdf;
  fdf.f = residuals;
  fdf.df = nullptr;  // finite-difference Jacobian
  fdf.fvv = nullptr;
  fdf.n = n;
  fdf.p = p;
  fdf.params = const_cast<Residuals*>(&r);
  gsl_multifit_nlinear_parameters params = gsl_multifit_nlinear_default_parameters();
  std::unique_ptr<gsl_multifit_nlinear_workspace, decltype(&gsl_multifit_nlinear_free)> ws(
      gsl_multifit_nlinear_alloc(gsl_multifit_nlinear_trust, &params, n, p), &gsl_multifit_nlinear_free);
  std::unique_ptr<gsl_vector, decltype(&gsl_vector_free)> x(gsl_vector_alloc(p), &gsl_vector_free);
  if (!ws || !x) return out;
  for (std::size_t i = 0; i < p; ++i) gsl_vector_set(x.get(), i, x0[i]);
  if (gsl_multifit_nlinear_init(x.get(), &fdf, ws.get()) != GSL_SUCCESS) return out;
  int info = 0;
  const int status = gsl_multifit_nlinear_driver(max_iter, 1e-10, 1e-10, 1e-10, nullptr, nullptr, &info, ws.get());
  const gsl_vector* sol = gsl_multifit_nlinear_position(ws.get());
  out.converged = status == GSL_SUCCESS;
  for (std::size_t i = 0; i < p; ++i) {
    out.x[i] = gsl_vector_get(sol, i);
    if (!std::isfinite(out.x[i])) out.converged = false;
  }
  return out;
}

}  // namespace lfo::model::detail
