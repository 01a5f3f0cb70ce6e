// validation.md T8, T9, T10: a single ball on the vibrating plate, bi-parabolic and sine.
// Flights are read from the ball's state sampled during free flight: from one sample (t, z, v)
// the apex of the current flight is t + v/g at height z + v²/(2g); the impact that ends it is
// the first root of z_ball − z_w − a after the sample.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>

#include "helpers.hpp"

using namespace lfo::sim;
using namespace lfo::sim::validation;

namespace {

constexpr double kPi = std::numbers::pi;

const char* kBall = R"(
[box]
lx = 3.0
ly = 3.0
[particles]
n = 1
rough = false
[drive]
amplitude = 1.0
omega = 1.0
[collision]
normal_restitution = 0.5
friction = 0.0
tc = 1e-6
[run]
duration = 1e9
sample_interval = 1e9
)";

/// The ball; `riding`: engine.riding's value ("auto", the default, or "true"/"false").
Simulation ball(const char* shape, double gamma, double e, double tc, double t0, double z, double vz, const char* riding = "auto") {
  // A config refuses e_n < 0.001 (docs/config.md: many-particle columns at e_n = 0 end in a Zeno
  // loop); the completely inelastic ball of T10 is the engine's law at e_n = 0 itself, set here on
  // the resolved parameters of a config at 0.001.
  Params p = params(kBall, {std::string("drive.shape=") + shape, "drive.gamma=" + fmt(gamma, 17),
                            "collision.normal_restitution=" + fmt(std::max(e, 0.001), 17), "collision.tc=" + fmt(tc, 17),
                            std::string("engine.riding=") + riding});
  if (e < 0.001) p.collision.e_n = p.wall_collision.e_n = e;
  ParticleStates s;
  s.r = {{1.5, 1.5, z}};
  s.v = {{0.0, 0.0, vz}};
  s.w = {{}};
  return Simulation(p, s, t0);
}

struct Flight {
  double apex_t, apex_z, impact_t;
};

/// Flights seen in samples every dt from the current time for `periods` drive periods; a sample
/// counts as in flight when the gap exceeds `min_gap`.
std::vector<Flight> flights(Simulation& sim, double periods, double dt, double min_gap = 1e-4) {
  const Drive& d = sim.drive();
  const double g = 1.0, a = 0.5, t_end = sim.time() + periods * d.period();
  std::vector<Flight> out;
  double last_key = NAN;
  while (sim.time() < t_end) {
    sim.advance_to(sim.time() + dt);
    const double t = sim.time(), z = sim.position(0).z, v = sim.velocity(0).z;
    if (z - a - d.at(t).z < min_gap) continue;
    const double key = v + g * t;  // constant within one flight
    if (!out.empty() && std::fabs(key - last_key) < 1e-9 * (1 + std::fabs(key))) continue;
    last_key = key;
    Flight f{t + v / g, z + v * v / (2 * g), NAN};
    // The impact ending this flight: bracket the root of the gap forward from the sample.
    auto gap = [&](double s) { return f.apex_z - 0.5 * g * (s - f.apex_t) * (s - f.apex_t) - a - d.at(s).z; };
    double lo = t, hi = t + 1e-3;
    while (gap(hi) > 0 && hi < t + 10 * d.period()) lo = hi, hi += 1e-3;
    for (int k = 0; k < 100; ++k) {
      const double mid = 0.5 * (lo + hi);
      (gap(mid) > 0 ? lo : hi) = mid;
    }
    f.impact_t = 0.5 * (lo + hi);
    out.push_back(f);
  }
  return out;
}

}  // namespace

TEST(ValidationT8, BallRestsBelowLiftOffAndLeavesAboveIt) {
  // Bi-parabolic: a resting ball stays for Γ < π²/8 = 1.2337 (Γ = 1.2); sine: it leaves for Γ > 1.
  // Start at the plate's lowest point (t = 3T/4, v_w = 0), at rest on it. t_c = 1e-4 for the long
  // rest. Twice: with riding off (the resting-contact guard holds the ball: T8 as the spec
  // defines it) and with the default engine.riding = "auto" (on at Γ = 1.2 < 1.97 and, on the
  // sine floor, 1.2 < 1.6: the ball rides where it rests and leaves where the floor falls away
  // faster than g).
  for (const char* riding : {"false", "auto"})
    for (const char* shape : {"biparabolic", "sine"}) {
      const double T = 2 * kPi / std::sqrt(1.2);
      Simulation sim = ball(shape, 1.2, 0.5, 1e-4, 0.75 * T, -1.0 + 0.5, 0.0, riding);
      double max_gap = 0;
      for (int k = 0; k < 20 * 200; ++k) {
        sim.advance_to(sim.time() + T / 200);
        max_gap = std::max(max_gap, sim.position(0).z - 0.5 - sim.drive().at(sim.time()).z);
      }
      figure("T8", std::string(shape) + " Gamma=1.2 riding=" + riding + " max_gap=" + fmt(max_gap, 3) +
                       " guard=" + std::to_string(sim.statistics().resting_guard) + " rides=" + std::to_string(sim.statistics().rides));
      if (std::string(shape) == "biparabolic") {
        EXPECT_LT(max_gap, 1e-6) << "stays on the plate";
      } else {
        EXPECT_GT(max_gap, 1e-3) << "lifts off (the discriminating case)";
      }
    }
}

TEST(ValidationT8, LiftOffPhaseAndSpeedAtGamma2) {
  // Γ = 2, A = 1 (ω = √2). Bi-parabolic: lift-off at t = kT with v = v0 = (4/π)Aω = 1.80063;
  // sine: first lift-off at ωt = π/6 with v = Aω cos(π/6) = 1.22474. From rest at the plate's
  // lowest point at t = 3T/4; the first flight's apex gives the lift-off time and speed exactly
  // (t_off = t_apex − v_off/g; z_apex = z_off + v_off²/(2g)). Tolerance 1e-5: the guard leaves
  // the resting ball up to u_min = |f2| t_c/4 ≈ 1e-6 faster than the plate.
  const double omega = std::sqrt(2.0), T = 2 * kPi / omega;
  for (const char* shape : {"biparabolic", "sine"}) {
    Simulation sim = ball(shape, 2.0, 0.5, 1e-6, 0.75 * T, -1.0 + 0.5, 0.0);
    const std::vector<Flight> f = flights(sim, 1.5, T / 400);
    ASSERT_FALSE(f.empty());
    const bool bp = std::string(shape) == "biparabolic";
    const double v_off = bp ? 4.0 / kPi * omega : omega * std::cos(kPi / 6);
    const double t_off = bp ? T : T + (kPi / 6) / omega;
    const double z_off = bp ? 0.5 : 0.5 + std::sin(kPi / 6);
    figure("T8", std::string(shape) + " Gamma=2 lift-off t=" + fmt(f[0].apex_t - v_off, 8) + " expected " + fmt(t_off, 8) +
                     " apex=" + fmt(f[0].apex_z, 8) + " expected " + fmt(z_off + v_off * v_off / 2, 8));
    EXPECT_NEAR(f[0].apex_t - v_off, t_off, 1e-5) << shape;
    EXPECT_NEAR(f[0].apex_z, z_off + v_off * v_off / 2, 1e-5) << shape;
  }
}

TEST(ValidationT9, PeriodOneOrbitAndItsImpactPhase) {
  // e = 0.5, A = 1, Γ ∈ {1.1, 1.2, 1.3}: start at the fixed point's impact with launch speed
  // πg/ω (lab) + 1%; after 200 periods the flight time is T to 1e-8 and, at Γ = 1.2, the impact
  // phase is 0.081195 (sine) or 0.078653 (bi-parabolic) of a period (validation.md T9).
  const double e = 0.5, G1 = kPi * (1 - e) / (1 + e);
  for (const char* shape : {"sine", "biparabolic"}) {
    for (double gamma : {1.1, 1.2, 1.3}) {
      const double omega = std::sqrt(gamma), T = 2 * kPi / omega;
      const bool bp = std::string(shape) == "biparabolic";
      double t_star;
      if (bp) {
        const double V = (1 - e) / (1 + e) * T / 2, v0 = 4.0 / kPi * omega;
        t_star = (T / 4) * (1 - V / v0);
      } else {
        t_star = std::acos(G1 / gamma) / omega;
      }
      const Drive d(bp ? DriveShape::biparabolic : DriveShape::sine, 1.0, omega);
      Simulation sim = ball(shape, gamma, e, 1e-6, t_star, d.at(t_star).z + 0.5 + 1e-12, 1.01 * kPi / omega);
      flights(sim, 200, T / 10);  // converge
      const std::vector<Flight> f = flights(sim, 4, T / 10);
      ASSERT_GE(f.size(), 3u);
      const double flight = f[2].impact_t - f[1].impact_t;
      const double phase = std::fmod(f[2].impact_t, T) / T;
      figure("T9", std::string(shape) + " Gamma=" + fmt(gamma, 3) + " flight/T-1=" + fmt(flight / T - 1, 3) +
                       " impact phase=" + fmt(phase, 7));
      EXPECT_NEAR(flight / T, 1.0, 1e-8) << shape << " Γ = " << gamma;
      if (gamma == 1.2) {
        EXPECT_NEAR(phase, bp ? 0.078653 : 0.081195, 2e-6) << shape;
      }
    }
  }
}

TEST(ValidationT9, PeriodDoublingAboveGamma2) {
  // At Γ = Γ2 + 0.02 the flight times alternate: sine Γ2 = 1.526824 gives a clean period-2 orbit
  // (1.066836 T / 0.933164 T); bi-parabolic Γ2 = 1.370778 only an irregular long/short alternation.
  const double e = 0.5;
  for (const char* shape : {"sine", "biparabolic"}) {
    const bool bp = std::string(shape) == "biparabolic";
    const double gamma = (bp ? 1.370778 : 1.526824) + 0.02, omega = std::sqrt(gamma), T = 2 * kPi / omega;
    // Start near the (now unstable) period-1 orbit, as in the period-1 test: from rest far above
    // the plate the ball may instead be caught in a chattering sequence of small hops.
    const double t_star = bp ? (T / 4) * (1 - ((1 - e) / (1 + e) * T / 2) / (4.0 / kPi * omega))
                             : std::acos(kPi * (1 - e) / (1 + e) / gamma) / omega;
    const Drive d(bp ? DriveShape::biparabolic : DriveShape::sine, 1.0, omega);
    Simulation sim = ball(shape, gamma, e, 1e-6, t_star, d.at(t_star).z + 0.5 + 1e-12, 1.01 * kPi / omega);
    flights(sim, 300, T / 10);
    const std::vector<Flight> f = flights(sim, 12, T / 20);
    ASSERT_GE(f.size(), 8u);
    double alternation = 0;  // mean |τ_k − τ_{k+1}| / T
    for (std::size_t k = 1; k + 2 < f.size(); ++k)
      alternation += std::fabs((f[k + 1].impact_t - f[k].impact_t) - (f[k + 2].impact_t - f[k + 1].impact_t)) / T;
    alternation /= static_cast<double>(f.size() - 3);
    const double tau1 = (f[2].impact_t - f[1].impact_t) / T, tau2 = (f[3].impact_t - f[2].impact_t) / T;
    figure("T9", std::string(shape) + " Gamma=" + fmt(gamma, 7) + " flights/T=" + fmt(tau1, 7) + "/" + fmt(tau2, 7) +
                     " mean alternation=" + fmt(alternation, 3));
    EXPECT_GT(alternation, 0.05) << shape;
    if (!bp) {
      EXPECT_NEAR(std::max(tau1, tau2), 1.066836, 1e-5);
      EXPECT_NEAR(std::min(tau1, tau2), 0.933164, 1e-5);
    }
  }
}

TEST(ValidationT10, CompletelyInelasticBallPeriodDoublingThreshold) {
  // e_n = 0, t_c = 1e-4, guard on: one flight per period below the threshold, alternating flight
  // times above it. Thresholds: sine √(π²+4) = 3.724192, bi-parabolic π²/4 = 2.4674; test at ±1%
  // (validation.md T10's tolerance) and compare the alternating flights with 1.0429/0.9571 T (sine
  // Γ = 3.75) and 1.0066/0.9932 T (bi-parabolic Γ = 2.5).
  struct Case { const char* shape; double gamma; bool alternates; double long_flight; };
  for (const Case& c : {Case{"sine", 3.724192 * 0.99, false, 0}, Case{"sine", 3.75, true, 1.0429},
                        Case{"biparabolic", 2.4674 * 0.99, false, 0}, Case{"biparabolic", 2.5, true, 1.0066}}) {
    const double omega = std::sqrt(c.gamma), T = 2 * kPi / omega;
    Simulation sim = ball(c.shape, c.gamma, 0.0, 1e-4, 0.75 * T, -0.5, 0.0);
    flights(sim, 600, T / 20, 1e-3);  // near the threshold the map contracts slowly (factor ≈ 0.93)
    const std::vector<Flight> f = flights(sim, 10, T / 100, 1e-3);
    ASSERT_GE(f.size(), 6u);
    // Impact-to-impact intervals: T below the threshold; alternating above it (the ball
    // relaunches at once when it lands while the plate falls faster than g).
    double alternation = 0;
    for (std::size_t k = 1; k + 2 < f.size(); ++k) {
      const double a = f[k + 1].impact_t - f[k].impact_t, b = f[k + 2].impact_t - f[k + 1].impact_t;
      alternation = std::max(alternation, std::fabs(a - b) / T);
    }
    figure("T10", std::string(c.shape) + " Gamma=" + fmt(c.gamma, 6) + " max |Δ impact interval|/T=" + fmt(alternation, 3));
    if (c.alternates) {
      EXPECT_NEAR(alternation, 2 * c.long_flight - 2, 0.002) << c.shape << " Γ = " << c.gamma;
    } else {
      // Below the threshold the intervals agree up to the resting guard's resolution: a resting
      // ball leaves with up to u_min = |f2| t_c/4 ≈ 1e-4 more than the plate, i.e. flight times
      // scatter by ~2 u_min/g ≈ 2e-4 t_g ≈ 5e-5 T. Above it they alternate by > 1e-2 T.
      EXPECT_LT(alternation, 5e-4) << c.shape << " Γ = " << c.gamma;
    }
  }
}
