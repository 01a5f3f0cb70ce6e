#include "lfo/model/models.hpp"

#include <cmath>
#include <sstream>

namespace lfo::model {
namespace {

void require_positive(const char* name, double x) {
  if (!(std::isfinite(x) && x > 0.0)) {
    std::ostringstream os;
    os << name << " = " << x << " is out of range: allowed a finite value > 0";
    throw InputError(os.str());
  }
}

}  // namespace

double omega0_continuum(double rho_g, double m_s, double g) {
  require_positive("rho_g", rho_g);
  require_positive("m_s", m_s);
  require_positive("g", g);
  return std::sqrt(g * rho_g / m_s);  // physics.md §7.1
}

double omega0_thermodynamic(double h_g, double gamma, double g) {
  require_positive("h_g", h_g);
  require_positive("gamma", gamma);
  require_positive("g", g);
  return std::sqrt(gamma * g / h_g);  // physics.md §7.2
}

double omega0_cushion(double h_cushion, double gamma, double g) {
  require_positive("h_cushion", h_cushion);
  return omega0_thermodynamic(h_cushion, gamma, g);  // the same spring, another height (§7.5)
}

ForcedOscillator ForcedOscillator::from_inputs(double rho_g, double m_s, double m_g, double S, double omega, double g) {
  require_positive("m_g", m_g);
  require_positive("omega", omega);
  if (!(std::isfinite(S) && S >= 0.0)) throw InputError("S is out of range: allowed a finite value >= 0");
  ForcedOscillator f;
  f.omega0 = omega0_continuum(rho_g, m_s, g);
  f.F0 = 1.5 * g * rho_g * S / m_s;                      // physics.md §7.1
  f.C = 0.5 * g * rho_g * S / m_s + g * (m_g / m_s - 1.0);  // the missing factor g restored (§7.1)
  f.omega = omega;
  return f;
}

void ForcedOscillator::rhs(double t, const double y[2], double dydt[2]) const {
  dydt[0] = y[1];
  dydt[1] = -omega0 * omega0 * y[0] + F0 * std::cos(2.0 * omega * t) + C;
}

double ForcedOscillator::exact(double t, double xi0) const {
  const double w02 = omega0 * omega0, d = w02 - 4.0 * omega * omega;
  return C / w02 + (xi0 - C / w02 - F0 / d) * std::cos(omega0 * t) + F0 * std::cos(2.0 * omega * t) / d;
}

}  // namespace lfo::model
