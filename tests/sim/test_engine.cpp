// The engine as a whole: validation.md T1 (E2 through the loop), T3 (TC drop test), T4 (energy
// conservation, short), the energy budget of a driven column, no overlap, determinism.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <numbers>
#include <string>
#include <utility>

#include "fixtures.hpp"
#include "lfo/base/hash.hpp"
#include "lfo/sim/config.hpp"
#include "lfo/sim/io/summary.hpp"
#include "lfo/sim/observe/recorder.hpp"
#include "lfo/sim/simulation.hpp"

using namespace lfo::sim;

namespace {

Params params(const std::string& toml, std::vector<std::string> sets = {}) { return parse_config(toml, sets, "test"); }

ParticleStates one_particle(Vec3 r, Vec3 v = {}, Vec3 w = {}) {
  ParticleStates s;
  s.r = {r};
  s.v = {v};
  s.w = {w};
  return s;
}

const char* kDrop = R"(
[box]
lx = 5.0
ly = 5.0
[particles]
n = 1
[drive]
shape = "none"
[collision]
normal_restitution = 0.95
tc = 1e-6
[run]
duration = 175.0
sample_interval = 1.0
[engine]
# T3 tests the TC model, which riding (engine.riding = "auto" turns it on without a drive) ends
# once the ball is slow: TEST(EngineTc, DropTestWithRidingByDefault) below.
riding = false
)";

/// Dissipative floor impacts of a ball dropped from rest with its bottom 10 above a fixed floor.
struct DropResult {
  std::uint64_t dissipative = 0;
  std::uint64_t guard = 0;
  double energy_late_drift = 0.0;
};
DropResult drop(double e_n, double tc, double t_end) {
  const Params p = params(kDrop, {"collision.normal_restitution=" + std::to_string(e_n), "collision.tc=" + std::to_string(tc),
                                  "run.duration=" + std::to_string(t_end)});
  Simulation sim(p, one_particle({2.5, 2.5, 10.5}));
  sim.advance_to(t_end - 0.5);
  const double e1 = sim.total_energy();
  sim.advance_to(t_end);
  const Statistics& s = sim.statistics();
  return {s.floor_collisions - s.tc_elastic, s.resting_guard, std::fabs(sim.total_energy() - e1) / e1};
}

}  // namespace

TEST(EngineTc, DropTestFirstImpactAtSqrt20) {
  const Params p = params(kDrop);
  Simulation sim(p, one_particle({2.5, 2.5, 10.5}));
  const double t1 = std::sqrt(20.0);
  sim.advance_to(t1 - 1e-9);
  EXPECT_EQ(sim.statistics().floor_collisions, 0u);
  sim.advance_to(t1 + 1e-9);
  ASSERT_EQ(sim.statistics().floor_collisions, 1u);
  // Rebound speed e_n √20 (minus g·1e-9 of flight since the impact).
  EXPECT_NEAR(sim.velocity(0).z, 0.95 * std::sqrt(20.0), 1e-8);
}

TEST(EngineTc, DropTestCountsDissipativeImpacts) {
  // T3 [DERIVED]: 313 (±1) dissipative impacts for e_n = 0.95, t_c = 1e-6; 24 for e_n = 0.5;
  // 223 for t_c = 1e-4. After t_∞ the ball bounces elastically and its energy stays constant;
  // the resting-contact guard (u_min = g t_c/4 = 2.5e-7 < v* = 4.76e-7) never fires.
  const DropResult a = drop(0.95, 1e-6, 175.0);
  EXPECT_NEAR(static_cast<double>(a.dissipative), 313.0, 1.0);
  EXPECT_EQ(a.guard, 0u);
  EXPECT_LT(a.energy_late_drift, 1e-12);  // elastic bounces of 1e-6 t_g: round-off only
  EXPECT_NEAR(static_cast<double>(drop(0.5, 1e-6, 14.0).dissipative), 24.0, 1.0);
  EXPECT_NEAR(static_cast<double>(drop(0.95, 1e-4, 175.0).dissipative), 223.0, 1.0);
}

TEST(EngineTc, DropTestWithRidingByDefault) {
  // The same drop with engine.riding = "auto" (on: no drive). The ball rides from the first
  // impact that leaves it slower than ride_speed = 0.01: e_n^k √20 < 0.01 first at
  // k = 119 (0.95^119 √20 = 0.009992; 0.95^118 √20 = 0.010518), and no event follows but samples.
  const Params p = params(kDrop, {"engine.riding=auto", "run.duration=200"});
  ASSERT_TRUE(p.engine.riding);
  Simulation sim(p, one_particle({2.5, 2.5, 10.5}));
  sim.advance_to(175.0);  // past t_∞ = √20 (1 + 2 e_n/(1 − e_n)) = 174.4
  const Statistics s = sim.statistics();
  EXPECT_EQ(s.floor_collisions - s.tc_elastic, 119u);
  EXPECT_EQ(sim.riders(), 1u);
  sim.advance_to(200.0);
  EXPECT_EQ(sim.statistics().floor_collisions, s.floor_collisions);
  EXPECT_NEAR(sim.position(0).z, 0.5, 1e-9);  // at rest on the floor
}

TEST(EngineFloor, E2BiparabolicContactThroughTheLoop) {
  // T1 E2 via the engine: A = 1, T = 1, ball at rest at z = 3.5, contact at t = 2.123728580549388,
  // normal-only collision (no spin, no tangential velocity) with e_n = 0.95 → v_p' = 9.89687872524011.
  const Params p = params(kDrop, {"drive.shape=biparabolic", "drive.amplitude=1.0", "drive.omega=6.283185307179586",
                                  "run.duration=3.0"});
  Simulation sim(p, one_particle({2.5, 2.5, 3.5}));
  const double tc = 2.123728580549388;
  sim.advance_to(tc - 1e-9);
  EXPECT_EQ(sim.statistics().floor_collisions, 0u);
  sim.advance_to(tc + 1e-9);
  ASSERT_EQ(sim.statistics().floor_collisions, 1u);
  EXPECT_NEAR(sim.velocity(0).z, 9.89687872524011, 1e-8);  // 1e-9 of flight: Δv = g·1e-9
  EXPECT_EQ(sim.statistics().events_by_type[static_cast<std::size_t>(EventType::segment)], 4u) << "segments 1..4 began";
}

TEST(EngineFloor, E3SineContactThroughTheLoop) {
  const Params p = params(kDrop, {"drive.shape=sine", "drive.amplitude=1.0", "drive.omega=6.283185307179586",
                                  "run.duration=3.0"});
  Simulation sim(p, one_particle({2.5, 2.5, 3.5}));
  const double tc = 2.1304017355398566;
  sim.advance_to(tc - 1e-8);
  EXPECT_EQ(sim.statistics().floor_collisions, 0u);
  sim.advance_to(tc + 1e-8);
  EXPECT_EQ(sim.statistics().floor_collisions, 1u);
}

namespace {
const char* kClosedBox = R"(
[box]
lx = 8.0
ly = 8.0
[particles]
n = 300
[drive]
shape = "none"
[collision]
normal_restitution = 1.0
friction = 0.0
[init]
temperature = 4.0
rotational_temperature = 1.0
[run]
duration = 1000.0
)";

void expect_conserved(const Params& p, std::uint64_t collisions) {
  Simulation sim(p);
  const double e0 = sim.total_energy();
  while (sim.statistics().collisions() < collisions) sim.advance_to(sim.time() + 1.0);
  // T4: drift below 1e-10 relative (asked over 1e7 collisions; here 1e6, the validation run does 1e7).
  EXPECT_LT(std::fabs(sim.total_energy() - e0) / e0, 1e-10);
  EXPECT_EQ(sim.statistics().energy.dissipation, 0.0) << "e_n = 1 with μ = 0 or β0 = 1: nothing dissipated";
  EXPECT_LT(sim.statistics().max_overlap, 1e-9);
}
}  // namespace

TEST(EngineEnergy, T4SmoothElasticClosedBoxConservesEnergy) { expect_conserved(params(kClosedBox), 1000000); }

TEST(EngineEnergy, T4RoughElasticClosedBoxConservesEnergy) {
  expect_conserved(params(kClosedBox, {"collision.tangential_restitution=1.0", "collision.friction=inf"}), 1000000);
}

namespace {
const char* kColumn = lfo::sim::test::kColumnToml;
}  // namespace

TEST(EngineEnergy, DrivenColumnBudgetCloses) {
  // E(t) − E(0) = W_wall − D + W_guard (physics.md §9.5). Every term is accumulated exactly as
  // applied, so the residual is round-off: ~1e-16 per collision on energies of O(10⁶).
  for (const char* shape : {"biparabolic", "sine"}) {
    Simulation sim(params(kColumn, {std::string("drive.shape=") + shape, "run.periods=40", "run.transient_periods=20"}));
    sim.run();
    const EnergyBudget& e = sim.statistics().energy;
    const double residual = sim.total_energy() - e.initial - (e.wall_work - e.dissipation + e.guard_work);
    EXPECT_LT(std::fabs(residual), 1e-11 * (e.wall_work + e.dissipation)) << shape;
    EXPECT_GT(e.wall_work, 0.0) << "the vibrating box feeds energy in";
    EXPECT_GT(sim.statistics().floor_collisions, 100u) << shape;
  }
}

TEST(EngineInvariants, NoOverlapAndInsideTheBoxAtEverySample) {
  // No overlap beyond 1e-9 d and no particle outside the box, checked over all pairs at every
  // sample, at S = 400 and S = 10⁴ (the engine issue's invariant).
  for (const char* S : {"400.0", "10000.0"}) {
    Simulation sim(params(kColumn, {std::string("drive.strength=") + S, "run.periods=60", "run.transient_periods=0",
                                    "run.sample_interval=0.25"}));
    double worst = 0.0;
    std::size_t samples = 0;
    sim.on_sample([&](const Simulation& s) { worst = std::max(worst, s.max_overlap_now()), ++samples; });
    sim.run();
    EXPECT_LT(worst, 1e-9) << "S = " << S;
    EXPECT_LT(sim.statistics().max_overlap, 1e-9) << "S = " << S;
    EXPECT_GT(samples, 200u);
  }
}

TEST(EngineDeterminism, SameConfigAndSeedSameBits) {
  const Params p = params(kColumn, {"run.periods=20", "run.transient_periods=20"});
  Simulation a(p), b(p);
  a.run();
  b.run();
  EXPECT_EQ(a.statistics().events, b.statistics().events);
  for (std::size_t i = 0; i < a.size(); ++i) {
    ASSERT_EQ(a.position(i), b.position(i));
    ASSERT_EQ(a.velocity(i), b.velocity(i));
    ASSERT_EQ(a.angular_velocity(i), b.angular_velocity(i));
  }
  Simulation c(params(kColumn, {"run.periods=20", "init.seed=7"}));
  c.run();
  EXPECT_NE(a.position(0), c.position(0));
}

namespace {
/// FNV-1a 64 over the final state (positions, velocities, spins by initial index) and the event
/// counts: any change of the engine's arithmetic or event order changes it.
std::uint64_t state_hash(const Simulation& sim) {
  std::uint64_t h = lfo::base::kFnv1aBasis;
  auto bytes = [&](const void* p, std::size_t n) { h = lfo::base::fnv1a(p, n, h); };
  for (std::size_t i = 0; i < sim.size(); ++i) {
    const Vec3 r = sim.position(i), v = sim.velocity(i), w = sim.angular_velocity(i);
    bytes(&r, sizeof r), bytes(&v, sizeof v), bytes(&w, sizeof w);
  }
  // The counts of the event types these runs know (riding's, added since, stay zero and are left
  // out, so that the recorded values hold).
  const Statistics s = sim.statistics();
  constexpr std::size_t known = static_cast<std::size_t>(EventType::release);
  bytes(s.events_by_type.data(), known * sizeof s.events_by_type[0]);
  for (std::size_t k = known; k < kEventTypes; ++k) EXPECT_EQ(s.events_by_type[k], 0u) << to_string(static_cast<EventType>(k));
  return h;
}
}  // namespace

TEST(EngineDeterminism, ArithmeticChecksumOfShortRuns) {
  // A regression guard, not a physics check (issue #10): the final state of three short runs —
  // the built-in column (neighbour lists, bi-parabolic floor), the same in "cells" mode, and a
  // periodic sine-driven box — hashed bit for bit. A refactoring must keep these; a change that
  // alters the arithmetic on purpose (a new rule, another event order) updates them and says why
  // in docs/validation.md. The values hold for this build (x86-64, GCC 12, no -ffast-math, no
  // FMA contraction); the AVX and scalar pair kernels give the same bits (LFO_SIMD=off). Recorded
  // on the engine before the rooms refactoring (commit dd732a0) and unchanged by it.
  const std::vector<std::string> column{"run.periods=20", "run.transient_periods=0"};
  std::vector<std::string> cells = column;
  cells.push_back("engine.neighbours=cells");
  const std::vector<std::string> periodic{"run.periods=20", "run.transient_periods=0", "box.x=periodic", "box.y=periodic",
                                          "box.lx=10", "box.ly=6", "drive.shape=sine"};
  const std::pair<const std::vector<std::string>*, std::uint64_t> cases[] = {
      {&column, 0xfea3a77940937e5aull}, {&cells, 0x9bcdd76e365a2de9ull}, {&periodic, 0xd066a774f2d6d3dcull}};
  for (const auto& [sets, expected] : cases) {
    Simulation sim(default_config(*sets));
    sim.run();
    std::printf("[figure] checksum %s: 0x%016llxull after %llu events\n", sets->back().c_str(),
                static_cast<unsigned long long>(state_hash(sim)), static_cast<unsigned long long>(sim.statistics().events));
    EXPECT_EQ(state_hash(sim), expected) << sets->back();
  }
}

TEST(EngineDeterminism, BothCalendarsGiveTheSameBits) {
  // The tournament tree and the bounded-horizon queue (calendar.hpp) pop the same (time, slot)
  // order, so a run is the same bit for bit whichever holds its events (LFO_CALENDAR forces one):
  // the built-in column (the tree by default), a rough inelastic bulk of 5000 (the tree) and one of
  // 70000 (the horizon queue by default, ~3 events per particle), each against the other kind.
  auto run = [](const Params& p, const char* kind) {
    if (kind) setenv("LFO_CALENDAR", kind, 1);
    Simulation sim(p);
    unsetenv("LFO_CALENDAR");
    sim.run();
    return std::pair{state_hash(sim), sim.statistics().events};
  };
  const std::string rough = "[collision]\nnormal_restitution=0.9\nfriction=0.2\n[run]\nduration=";
  const std::vector<std::string> column{"run.periods=20", "run.transient_periods=0"};
  const Params cases[] = {default_config(column),
                          params(bulk_config_toml(5000, 0.4) + rough + "0.5\nsample_interval=0.5\n"),
                          params(bulk_config_toml(70000, 0.4) + rough + "0.3\nsample_interval=0.3\n")};
  for (const Params& p : cases) {
    const auto [h_tree, n_tree] = run(p, "tree");
    const auto [h_horizon, n_horizon] = run(p, "horizon");
    EXPECT_GT(n_tree, 3 * static_cast<std::uint64_t>(p.particles.n)) << "a run long enough to roll the horizon's window";
    EXPECT_EQ(n_tree, n_horizon) << p.particles.n << " particles";
    EXPECT_EQ(h_tree, h_horizon) << p.particles.n << " particles";
  }
}

TEST(EngineBulk, ElasticHardSpheresPressureNearCarnahanStarling) {
  // Quick version of T5 (the validation run is longer and tighter): φ = 0.3, N = 500, smooth
  // elastic spheres. Z_KLM(0.3) = 3.98426. With ~100 collisions per particle the statistical
  // error of Z is about 1%; 4% catches a wrong virial or a missed collision.
  const double phi = 0.3, n = 500;
  const Params p = params(bulk_config_toml(500, phi) + "[collision]\nnormal_restitution=1.0\nfriction=0.0\n[run]\ntransient=5.0\nduration=10.0\n",
                          {"particles.rough=false"});
  // Through the summary (observe/moments.hpp: the window's moments and the virial's change).
  Simulation sim(p);
  observe::Recorder rec(p);
  sim.on_sample([&rec](const Simulation& x) { rec.sample(x); });
  sim.run();
  const Statistics& s = sim.statistics();
  const nlohmann::json j = io::summary_json(sim, rec, 0.0);
  const double T = j["temperature"].get<double>();
  EXPECT_NEAR(T, 1.0, 1e-9) << "elastic: the temperature stays at its initial value";
  const double Z = j["compressibility_factor"].get<double>();
  EXPECT_NEAR(Z / 3.98426 - 1.0, 0.0, 0.04);
  EXPECT_NEAR(j["pressure"]["total"].get<double>() / (n / (p.box.lx * p.box.ly * p.box.lz) * T * Z) - 1.0, 0.0, 1e-12);
  // Exact identity for elastic hard spheres (T5): ω_c = 6 (Z − 1) √(T/π m) / σ, here within 4%.
  const double omega_c = j["collision_rate_per_particle"].get<double>();
  EXPECT_NEAR(omega_c * n * 10.0 / 2.0, static_cast<double>(rec.moments().samples() > 0 ? s.pair_collisions - rec.moments().pair_collisions_at_start() : 0), 1e-6);
  EXPECT_NEAR(omega_c / (6.0 * (Z - 1.0) * std::sqrt(T / std::numbers::pi)) - 1.0, 0.0, 0.04);
  EXPECT_LT(s.max_overlap, 1e-9);
}

TEST(EngineZeno, AJammedRowIsNamedInTheZenoMessage) {
  // Issue #12 item 1: side walls 5 d apart hold 5 touching particles from wall to wall with no
  // play, so a row that moves at all collides endlessly at one instant (the undriven 5 × 5 column
  // settled into such a floor layer and stopped at t = 20.9). The engine cannot make progress
  // there; what it owes the user is a message that names the cause and the way out.
  const Params p = params(kDrop, {"particles.n=5", "gravity.g=0.0", "run.duration=1.0", "run.sample_interval=1.0"});
  ParticleStates s;
  for (int k = 0; k < 5; ++k) s.r.push_back({0.5 + k, 2.5, 0.5}), s.v.push_back({k == 0 ? 1e-3 : 0.0, 0.0, 0.0}), s.w.push_back({});
  Simulation sim(p, s);
  try {
    sim.run();
    FAIL() << "a jammed row ran on";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("jammed row"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("box.lx = 5.01"), std::string::npos) << e.what();
  }
}
