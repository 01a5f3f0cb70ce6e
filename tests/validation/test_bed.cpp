// A bouncing bed (issue #12 item 1; docs/performance.md "The bed against t_c"): the built-in
// column (N = 300, 5 × 5, F = 12) on the bi-parabolic floor at A = 1, Γ = 2, against the completely
// inelastic ball on the same floor, against the TC model's t_c and with riding. The floor stress σ_b
// (observe/floor_stress.hpp) folded over the drive phase shows the bed's flight: the phases in
// which the floor carries less than 2% of the weight.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <vector>

#include "helpers.hpp"
#include "lfo/sim/observe/recorder.hpp"

using namespace lfo::sim;
using namespace lfo::sim::validation;

namespace {

constexpr int kBins = 50;  // phase bins; samples every 0.01 T: two per bin

struct Bed {
  double mean_z = 0, liftoff = NAN, landing = NAN, rise = 0, events_per_period = 0;
};

Bed bouncing_bed(double tc, bool riding = false) {
  const std::string t = fmt(tc, 3);
  const Params p = default_config(std::vector<std::string>{"drive.strength=2.0", "collision.tc=" + t, "wall_collision.tc=" + t,
                                                           "run.periods=30", "run.transient_periods=10", "run.sample_interval=0.01",
                                                           "output.phase=false", riding ? "engine.riding=true" : "engine.riding=false"});
  Simulation sim(p);
  observe::Recorder rec(p);
  sim.on_sample([&rec](const Simulation& s) { rec.sample(s); });
  sim.run();
  const auto& time = rec.series().time();
  const auto& z = rec.series().z_cm();
  const auto& zw = rec.series().wall_z();
  const auto& sigma = rec.floor_stress().floor_stress();
  const double T = p.derived.period, weight = static_cast<double>(sim.size()) * p.gravity.g / (p.box.lx * p.box.ly);
  std::vector<double> stress(kBins, 0.0), height(kBins, 0.0), ns(kBins, 0.0), nh(kBins, 0.0);
  for (std::size_t k = 0; k < time.size(); ++k) {
    const auto b = static_cast<std::size_t>(std::fmod(time[k] / T, 1.0) * kBins + 1e-9) % kBins;
    height[b] += z[k] - zw[k], nh[b] += 1;
    if (k > 0) {
      const auto c = static_cast<std::size_t>(std::fmod(0.5 * (time[k] + time[k - 1]) / T, 1.0) * kBins) % kBins;
      stress[c] += sigma[k - 1] / weight, ns[c] += 1;
    }
  }
  Bed bed;
  double lo = INFINITY, hi = -INFINITY, zsum = 0;
  for (double x : z) zsum += x;
  bed.mean_z = zsum / static_cast<double>(z.size());
  for (int b = 0; b < kBins; ++b) {
    const double h = height[b] / nh[b];
    lo = std::min(lo, h), hi = std::max(hi, h);
  }
  bed.rise = hi - lo;
  // The flight: the first airborne bin after phase 0, and the first bin after it that is not.
  int b = 0;
  while (b < kBins && stress[b] / ns[b] >= 0.02) ++b;
  bed.liftoff = static_cast<double>(b) / kBins;
  while (b < kBins && stress[b] / ns[b] < 0.02) ++b;
  bed.landing = static_cast<double>(b) / kBins;
  bed.events_per_period = static_cast<double>(sim.statistics().events) / (p.derived.t_end / T);
  return bed;
}

/// The completely inelastic ball on the bi-parabolic floor, launched at phase 0 with the floor's
/// velocity v0 (physics.md §2.1): its landing phase and its largest height above the floor.
std::pair<double, double> inelastic_ball(double gamma) {
  const double omega = std::sqrt(gamma), T = 2 * std::numbers::pi / omega, v0 = 8 / T, alpha = 32 / (T * T);
  auto zw = [&](double s) { return s < T / 2 ? v0 * s - alpha * s * s / 2 : -(v0 * (s - T / 2) - alpha * (s - T / 2) * (s - T / 2) / 2); };
  auto gap = [&](double s) { return v0 * s - s * s / 2 - zw(s); };
  double s = 0, top = 0;
  const double ds = T / 100000;
  while (s < T && gap(s + ds) > 0) s += ds, top = std::max(top, gap(s));
  return {s / T, top};
}

}  // namespace

TEST(ValidationBed, BouncingBedAgainstTheInelasticBallAndTc) {
  const auto [ball_landing, ball_top] = inelastic_ball(2.0);
  EXPECT_NEAR(ball_landing, 0.889, 0.001);  // data/results/bed-tc.md
  // And riding (engine.riding, docs/engine.md "Riding") at the default t_c = 1e-6: the same bed.
  const Bed a = bouncing_bed(1e-3), b = bouncing_bed(1e-4), c = bouncing_bed(1e-6, true);
  for (const auto& [name, bed] : {std::pair{"t_c=1e-3", a}, std::pair{"t_c=1e-4", b}, std::pair{"t_c=1e-6 riding", c}})
    figure("bed", std::string("Gamma=2 ") + name + " <z_cm>=" + fmt(bed.mean_z, 4) + " rise=" + fmt(bed.rise, 4) + " flight " +
                      fmt(bed.liftoff, 3) + " -> " + fmt(bed.landing, 3) + " events/period=" + fmt(bed.events_per_period, 3) +
                      " (ball: lands at " + fmt(ball_landing, 4) + ", rises " + fmt(ball_top, 4) + ")");
  for (const Bed& bed : {a, b, c}) {
    // The floor falls away faster than g from phase 0: the bed leaves within 0.1 T (the layers
    // still arriving from the last landing smear it; measured 0.06-0.08 T for t_c = 1e-3 … 1e-6).
    EXPECT_LE(bed.liftoff, 0.1);
    // Its lowest layer lands before the ball would (measured 0.74-0.78 T against 0.889 T) ...
    EXPECT_GT(bed.landing, 0.6);
    EXPECT_LT(bed.landing, ball_landing);
    // ... and its centre rises less than the ball (it leaves with the floor's velocity at most
    // and is caught by its lowest layer's landing): measured 0.79-0.81 of the ball's 1.90 d.
    EXPECT_LT(bed.rise, ball_top);
    EXPECT_GT(bed.rise, 0.7 * ball_top);
  }
  // t_c = 1e-3 and 1e-4 give the same bed: ⟨z_cm⟩ within 4% (measured 1.5% apart over 40
  // periods; 30 periods of one run scatter by ~2%), the rise within 5% (measured 1.6%).
  EXPECT_NEAR(a.mean_z / b.mean_z, 1.0, 0.04);
  EXPECT_NEAR(a.rise / b.rise, 1.0, 0.05);
  // Riding gives the same bed within the same tolerances (measured: ⟨z_cm⟩ 0.3% and the rise 1.8%
  // from t_c = 1e-4's; docs/performance.md "Riding").
  EXPECT_NEAR(c.mean_z / b.mean_z, 1.0, 0.04);
  EXPECT_NEAR(c.rise / b.rise, 1.0, 0.05);
}

TEST(ValidationBed, ASettledBedPacksBetweenLooseAndClosePacking) {
  // A bed at rest (issue #12 item 1), which without riding costs ~10/t_c events per particle and
  // t_g for good: N = 500 rough spheres (the defaults: e = 0.95, β0 = 0.95, μ = 0.1) dropped from
  // the lattice onto the fixed floor of a 10.01 × 10.01 box (off the whole number: a crystalline
  // floor row would jam), with riding. Every particle rides by t = 40 (measured: by t ≈ 20, after
  // 1.8·10⁷ events), and the packing fraction between z = 1 and 3 (above the ordered floor layer,
  // below the loose top) lies between random loose packing, 0.55 (the limit of high friction,
  // Onoda & Liniger, PRL 64, 2727 (1990)), and random close packing, 0.64 (frictionless, Scott &
  // Kilgour, J. Phys. D 2, 863 (1969)): measured 0.609, as low friction and inelastic settling
  // lead one to expect (a bed frozen too early, or riders perched, would fall below 0.55).
  const Params p = parse_config(R"(
[box]
lx = 10.01
ly = 10.01
[particles]
n = 500
[drive]
shape = "none"
[run]
duration = 40
sample_interval = 1
[engine]
riding = true
)",
                                {}, "validation");
  Simulation sim(p);
  sim.run();
  double in_slab = 0, z_cm = 0;
  for (std::size_t i = 0; i < sim.size(); ++i) {
    const double z = sim.position(i).z;
    in_slab += z >= 1.0 && z < 3.0;
    z_cm += z / static_cast<double>(sim.size());
  }
  const double phi = in_slab * std::numbers::pi / 6.0 / (p.box.lx * p.box.ly * 2.0);
  figure("bed", "settled N=500 bed: riders=" + std::to_string(sim.riders()) + " events=" + std::to_string(sim.statistics().events) +
                    " phi(1<=z<3)=" + fmt(phi, 4) + " <z>=" + fmt(z_cm, 4));
  EXPECT_EQ(sim.riders(), sim.size());
  EXPECT_GT(phi, 0.55);
  EXPECT_LT(phi, 0.64);
  EXPECT_LT(sim.statistics().max_overlap, 1e-9);
}
