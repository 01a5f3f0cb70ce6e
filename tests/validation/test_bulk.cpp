// validation.md T4 (long), T5, T6, T7: bulk hard-sphere physics in a periodic box.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>

#include "helpers.hpp"

using namespace lfo::sim;
using namespace lfo::sim::validation;

namespace {

struct Equilibrium {
  double Z = 0, omega_c = 0, T = 0, kurtosis = 0;
};

/// Elastic smooth hard spheres: equilibrate 200 collisions per particle, then average ≥ 2000
/// collisions per particle (T5).
Equilibrium equilibrium(int n, double phi, const char* neighbours) {
  const Params p = params(bulk_toml(n, phi), {"particles.rough=false", "collision.normal_restitution=1.0",
                                               "collision.friction=0.0", "collision.tc=0.0", "run.duration=1e9",
                                               "run.sample_interval=1e9", std::string("engine.neighbours=") + neighbours});
  Simulation sim(p);
  const double chi = (1 - phi / 2) / std::pow(1 - phi, 3);
  const double rate = 4 * std::sqrt(std::numbers::pi) * (6 * phi / std::numbers::pi) * chi;  // ω_E at T = 1
  const double t_eq = 200.0 / rate, t_run = 2000.0 / rate;
  sim.advance_to(t_eq);
  const Statistics s0 = sim.statistics();
  // Sample the velocities 200 times over the window for T and the kurtosis of v_x.
  double sum2 = 0, sum4 = 0, cnt = 0;
  for (int k = 1; k <= 200; ++k) {
    sim.advance_to(t_eq + t_run * k / 200.0);
    for (std::size_t i = 0; i < sim.size(); ++i) {
      const double vx = sim.velocity(i).x;
      sum2 += vx * vx, sum4 += vx * vx * vx * vx, cnt += 1;
    }
  }
  const Statistics& s = sim.statistics();
  Equilibrium e;
  e.T = sum2 / cnt;  // m = 1; elastic: T stays at its initial value 1
  const double virial = s.virial - s0.virial;  // Σ r_ij·Δp over the window (window starts at t = 0)
  e.Z = 1.0 + virial / (3.0 * n * e.T * t_run);
  e.omega_c = 2.0 * static_cast<double>(s.pair_collisions - s0.pair_collisions) / (n * t_run);
  e.kurtosis = (sum4 / cnt) / (e.T * e.T);
  EXPECT_LT(s.max_overlap, 1e-9);
  return e;
}

}  // namespace

TEST(ValidationT5, PressureAndCollisionRateOfElasticHardSpheres) {
  struct Row { double phi, Z_klm; };
  for (const Row& r : {Row{0.10, 1.52163}, Row{0.20, 2.40937}, Row{0.30, 3.98426}, Row{0.40, 6.94568}, Row{0.45, 9.40293}}) {
    for (const char* mode : {"lists", "cells"}) {
      if (std::string(mode) == "cells" && r.phi != 0.45 && r.phi != 0.10) continue;  // both searches at the ends
      const Equilibrium e = equilibrium(2000, r.phi, mode);
      const double chi = (1 - r.phi / 2) / std::pow(1 - r.phi, 3);
      const double omega_E = 4 * std::sqrt(std::numbers::pi) * (6 * r.phi / std::numbers::pi) * chi * std::sqrt(e.T);
      const double identity = 6 * (e.Z - 1) * std::sqrt(e.T / std::numbers::pi);
      figure("T5", std::string(mode) + " phi=" + fmt(r.phi, 2) + " Z=" + fmt(e.Z) + " Z/Z_KLM-1=" + fmt(e.Z / r.Z_klm - 1, 3) +
                       " omega_c/omega_E-1=" + fmt(e.omega_c / omega_E - 1, 3) + " omega_c/identity-1=" +
                       fmt(e.omega_c / identity - 1, 3) + " kurtosis=" + fmt(e.kurtosis, 4));
      // Tolerances of validation.md T5: Z within 0.5% of KLM (CS itself is 0.02–0.3% low);
      // ω_c within 1% of Enskog–CS; the EOS-free identity ω_c = 6(Z−1)√(T/πm)/σ within 0.3%
      // (both sides from the same run); Maxwellian v_x: kurtosis 3 ± 0.02.
      EXPECT_NEAR(e.Z / r.Z_klm, 1.0, 0.005) << mode << " φ = " << r.phi;
      EXPECT_NEAR(e.omega_c / omega_E, 1.0, 0.01) << mode << " φ = " << r.phi;
      EXPECT_NEAR(e.omega_c / identity, 1.0, 0.003) << mode << " φ = " << r.phi;
      EXPECT_NEAR(e.kurtosis, 3.0, 0.02) << mode << " φ = " << r.phi;
    }
  }
}

TEST(ValidationT6, HaffsLawForSmoothInelasticSpheres) {
  // T(C) = T0 exp(−(1 − e²) C/3) with C collisions per particle; fitted rate within 2%. The TC
  // model (t_c = 1e-6) must not change it.
  struct Case { double phi, e; };
  for (const Case& c : {Case{0.10, 0.90}, Case{0.20, 0.98}}) {
    Simulation sim(params(bulk_toml(4000, c.phi), {"particles.rough=false", "collision.normal_restitution=" + fmt(c.e, 17),
                                                   "collision.friction=0.0", "collision.tc=1e-6", "run.duration=1e9",
                                                   "run.sample_interval=1e9"}));
    const double n = 4000;
    // Fit ln T against C over C ∈ [5, C(T = 0.1 T0)] by least squares.
    double sx = 0, sy = 0, sxx = 0, sxy = 0, m = 0, T = 1, mean_flow = 0;
    const double dt = 0.02 / (1 + 20 * c.phi);
    while (T > 0.1) {
      sim.advance_to(sim.time() + dt);
      double v2 = 0;
      Vec3 mom{};
      for (std::size_t i = 0; i < sim.size(); ++i) v2 += norm2(sim.velocity(i)), mom += sim.velocity(i);
      T = v2 / (3 * n);
      mean_flow = std::max(mean_flow, norm2(mom) / n / (3 * n * T));
      const double C = 2.0 * static_cast<double>(sim.statistics().pair_collisions) / n;
      if (C < 5) continue;
      sx += C, sy += std::log(T), sxx += C * C, sxy += C * std::log(T), m += 1;
    }
    const double slope = (m * sxy - sx * sy) / (m * sxx - sx * sx);
    const double expected = -(1 - c.e * c.e) / 3;
    figure("T6", "phi=" + fmt(c.phi, 2) + " e=" + fmt(c.e, 3) + " dlnT/dC=" + fmt(slope) + " expected=" + fmt(expected) +
                     " ratio-1=" + fmt(slope / expected - 1, 3) + " tc_elastic=" + std::to_string(sim.statistics().tc_elastic));
    EXPECT_NEAR(slope / expected, 1.0, 0.02) << "φ = " << c.phi << ", e = " << c.e;
    EXPECT_LT(mean_flow, 0.01) << "no clustering or shear instability before T/T0 = 0.1";
  }
}

TEST(ValidationT7, RoughSpheresHcsTemperatureRatio) {
  // R = T_rot/T_tr → h + sqrt(1 + h²) for constant β (μ = ∞), q = 0.4, from equipartition, at
  // φ = 0.05, N = 4000. R relaxes within ~15 collisions per particle; later the cooling gas starts
  // to form clusters and shear modes (their flow counts as T_tr), so R is averaged over
  // C ∈ [15, 30] collisions per particle. Tolerance 5% (validation.md T7: the Maxwellian
  // approximation behind the formula is good to a few %, worst at intermediate β and strong
  // inelasticity, as at (0.8, 0.5)).
  // One run's R scatters by ±2% between seeds (the cooling gas's incipient clustering differs
  // from run to run: e_n = 0.8, β = 0.5, six seeds: 0.976–1.029), so R is the mean of six seeds,
  // good to about ±0.8%.
  struct Case { double e, beta, R, tol; };
  constexpr int kSeeds = 6;
  for (const Case& c : {Case{0.95, 0.95, 1.03654, 0.05}, Case{0.9, 0.0, 0.57379, 0.05}, Case{1.0, 0.0, 0.4, 0.05},
                        Case{0.8, 0.5, 1.04288, 0.05}}) {
    double sum = 0, sum2 = 0, samples = 0;
    for (int seed = 1; seed <= kSeeds; ++seed) {
      Simulation sim(params(bulk_toml(4000, 0.05),
                            {"collision.normal_restitution=" + fmt(c.e, 17), "collision.tangential_restitution=" + fmt(c.beta, 17),
                             "collision.friction=inf", "init.rotational_temperature=1.0", "init.seed=" + std::to_string(seed),
                             "run.duration=1e9", "run.sample_interval=1e9"}));
      const double n = 4000;
      double acc = 0, cnt = 0, C = 0;
      while (C < 30) {
        sim.advance_to(sim.time() + 0.05);
        C = 2.0 * static_cast<double>(sim.statistics().pair_collisions) / n;
        if (C < 15) continue;
        double tr = 0, rot = 0;
        for (std::size_t i = 0; i < sim.size(); ++i) tr += norm2(sim.velocity(i)), rot += 0.1 * norm2(sim.angular_velocity(i));
        acc += rot / tr, cnt += 1;
      }
      sum += acc / cnt, sum2 += (acc / cnt) * (acc / cnt), samples += cnt;
    }
    const double R = sum / kSeeds, sd = std::sqrt(std::max(0.0, sum2 / kSeeds - R * R) * kSeeds / (kSeeds - 1));
    figure("T7", "e_n=" + fmt(c.e, 3) + " beta=" + fmt(c.beta, 3) + " R=" + fmt(R) + " theory=" + fmt(c.R) +
                     " ratio-1=" + fmt(R / c.R - 1, 3) + " seed_sd=" + fmt(sd, 2) + " samples=" + fmt(samples, 5));
    EXPECT_NEAR(R / c.R, 1.0, c.tol) << "e_n = " << c.e << ", β = " << c.beta;
  }
}

TEST(ValidationT4, EnergyConservedOverTenMillionCollisions) {
  // Closed box with gravity, e_n = 1: (a) smooth, (b) rough elastic (β0 = 1, μ = ∞). Drift below
  // 1e-10 relative over 1e7 collisions; for (b) ⟨T_rot⟩ = ⟨T_tr⟩ within 1%.
  const char* box = "[box]\nlx=8.0\nly=8.0\n[particles]\nn=300\n[drive]\nshape='none'\n[collision]\nnormal_restitution=1.0\n"
                    "friction=0.0\n[init]\ntemperature=4.0\nrotational_temperature=1.0\n[run]\nduration=1e9\n";
  for (int rough = 0; rough <= 1; ++rough) {
    std::vector<std::string> sets = {"run.sample_interval=1e9"};
    if (rough) sets.insert(sets.end(), {"collision.tangential_restitution=1.0", "collision.friction=inf"});
    Simulation sim(params(box, sets));
    const double e0 = sim.total_energy();
    double tr = 0, rot = 0;
    while (sim.statistics().collisions() < 10'000'000) {
      sim.advance_to(sim.time() + 1.0);
      for (std::size_t i = 0; i < sim.size(); ++i) tr += norm2(sim.velocity(i)), rot += 0.1 * norm2(sim.angular_velocity(i));
    }
    const double drift = std::fabs(sim.total_energy() - e0) / e0;
    figure("T4", std::string(rough ? "rough" : "smooth") + " drift=" + fmt(drift, 3) + " Trot/Ttr=" + fmt(rot / tr, 5) +
                     " collisions=" + std::to_string(sim.statistics().collisions()));
    EXPECT_LT(drift, 1e-10);
    if (rough) {
      EXPECT_NEAR(rot / tr, 1.0, 0.01);
    }
  }
}
