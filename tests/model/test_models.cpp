// The ω₀ predictions (physics.md §7.1, §7.2) and the forced oscillator's exact solution (T15).
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "lfo/model/models.hpp"

using namespace lfo::model;

TEST(Models, ContinuumOmega0) {
  // ω₀² = g ρ_g/m_s: ρ_g = 0.5 per d³, m_s = 2 per d² → ω₀ = 0.5 exactly.
  EXPECT_EQ(omega0_continuum(0.5, 2.0), 0.5);
  EXPECT_EQ(omega0_continuum(0.5, 2.0, 4.0), 1.0);
}

TEST(Models, ThermodynamicOmega0) {
  // ω₀² = γ g/h_g: γ = 1.67, h_g = 16.7 → ω₀ = √0.1.
  EXPECT_NEAR(omega0_thermodynamic(16.7), std::sqrt(0.1), 1e-15);
  EXPECT_NEAR(omega0_thermodynamic(3.0, 4.0 / 3.0), std::sqrt(4.0 / 9.0), 1e-15);
}

TEST(Models, BadInputNamesTheQuantity) {
  EXPECT_THROW(omega0_continuum(-1.0, 1.0), InputError);
  EXPECT_THROW(omega0_continuum(1.0, 0.0), InputError);
  EXPECT_THROW(omega0_thermodynamic(std::numeric_limits<double>::quiet_NaN()), InputError);
  try {
    omega0_continuum(0.1, -2.0);
    FAIL() << "a negative m_s was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("m_s = -2 is out of range"), std::string::npos) << e.what();
  }
}

TEST(ForcedOscillator, ExactSolutionSatisfiesTheEquation) {
  // T15: ξ(t) solves ξ'' + ω₀² ξ = F₀ cos 2ωt + C with ξ(0) = ξ0, ξ'(0) = 0. Check the ODE residual by
  // central differences (h = 1e-4: truncation ~h² ξ'''' ≈ 1e-8 relative to the forcing scale).
  const ForcedOscillator f = ForcedOscillator::from_inputs(0.3, 1.5, 2.5, 400.0, 20.0);
  EXPECT_NEAR(f.omega0, std::sqrt(0.2), 1e-15);
  EXPECT_NEAR(f.F0, 1.5 * 0.3 * 400 / 1.5, 1e-12);
  EXPECT_NEAR(f.C, 0.5 * 0.3 * 400 / 1.5 + (2.5 / 1.5 - 1.0), 1e-12);
  const double xi0 = 3.0, h = 1e-4;
  EXPECT_NEAR(f.exact(0.0, xi0), xi0, 1e-12);
  EXPECT_NEAR((f.exact(h, xi0) - f.exact(-h, xi0)) / (2 * h), 0.0, 1e-6);
  for (double t : {0.3, 1.7, 5.2}) {
    const double acc = (f.exact(t + h, xi0) - 2 * f.exact(t, xi0) + f.exact(t - h, xi0)) / (h * h);
    double y[2] = {f.exact(t, xi0), 0.0}, dy[2];
    f.rhs(t, y, dy);
    EXPECT_NEAR(acc, dy[1], 1e-4 * f.F0) << t;
  }
}
