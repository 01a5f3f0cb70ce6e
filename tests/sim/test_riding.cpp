// Riding (engine.riding; docs/engine.md, "Riding"): the free–rider contact search
// against a brute-force scan, a settling bed that comes to rest in a bounded number of events,
// the energy and momentum books with riders, a checkpoint with riders resumed bit for bit, and
// a ball that lifts off exactly where the floor starts to fall away faster than g.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include "lfo/base/hash.hpp"
#include "lfo/sim/config.hpp"
#include "lfo/sim/io/run_folder.hpp"
#include "lfo/sim/observe/recorder.hpp"
#include "lfo/sim/io/sections.hpp"
#include "lfo/sim/predict.hpp"
#include "lfo/sim/simulation.hpp"

using namespace lfo::sim;

namespace {

/// The gap of a free sphere (ri, vi at t0, under g) and a rider (x, y, z') carried by the floor.
double rider_gap(const Drive& d, double t0, const Vec3& ri, const Vec3& vi, double g, const Vec3& rider, double tau) {
  const Vec3 r{ri.x + vi.x * tau - rider.x, ri.y + vi.y * tau - rider.y, ri.z + tau * (vi.z - 0.5 * g * tau) - (d.at(t0 + tau).z + rider.z)};
  return norm(r) - 1.0;
}

// The undriven column of issue #12 item 1: 5 × 5 (walls a whole number of diameters apart), N = 50,
// rough, e = 0.95, dropped from the lattice; without riding it dies at t ≈ 21 of a jammed floor
// row (docs/performance.md).
const std::string kUndriven = R"(
[box]
lx = 5
ly = 5
[particles]
n = 50
[drive]
shape = "none"
[run]
duration = 60
sample_interval = 1
)";
const std::string kSettle = kUndriven + "[engine]\nriding = true\n";

Params settle(std::vector<std::string> sets = {}) { return parse_config(kSettle, sets, "test"); }

double momentum_z(const Simulation& sim) {
  double p = 0.0;
  for (std::size_t i = 0; i < sim.size(); ++i) p += sim.velocity(i).z;
  return p;
}

}  // namespace

TEST(RiderContact, FindsTheFirstContactOfAFineScan) {
  // Random approaches of a free sphere to a rider on each drive. A fine scan (10⁵ steps over the
  // horizon) brackets the first crossing of the gap through zero; the search must land at most
  // one scan step before it (it reports the contact where the gap has closed to 1e-10 d), never
  // after it, and with the gap there in [−1e-12, 1e-10] d (its documented slack and touch).
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  int hits = 0;
  for (const DriveShape shape : {DriveShape::none, DriveShape::biparabolic, DriveShape::sine}) {
    const Drive drive(shape, 1.0, std::sqrt(2.0));
    for (int trial = 0; trial < 300; ++trial) {
      const double t0 = 10.0 * (u(rng) + 1.0), g = 1.0, horizon = 2.0;
      const Vec3 rider{2.5, 2.5, 0.5};
      Vec3 dir{u(rng), u(rng), u(rng) + 1.2};
      dir = (1.0 / norm(dir)) * dir;
      const double z_w = drive.at(t0).z;
      const Vec3 ri = Vec3{rider.x, rider.y, rider.z + z_w} + (1.0 + 0.5 * (u(rng) + 1.0)) * dir;
      const Vec3 vi = Vec3{0.3 * u(rng), 0.3 * u(rng), 0.5 * u(rng)} + Vec3{0.0, 0.0, drive.at(t0).v} - 0.5 * dir;
      const RiderContact c = predict_rider_contact(drive, t0, ri, vi, g, rider, horizon, 1e-12);
      ASSERT_FALSE(c.exhausted);
      constexpr int kSteps = 100000;
      const double ds = horizon / kSteps;
      double first = kNever;
      for (int k = 1; k <= kSteps && first == kNever; ++k)
        if (rider_gap(drive, t0, ri, vi, g, rider, k * ds) < 0.0) first = k * ds;
      if (first == kNever) {
        // No crossing on the scan: the search finds none either, or a contact grazing within a
        // scan step (the gap's minimum between two scan points).
        if (c.tau < kNever) {
          EXPECT_LT(rider_gap(drive, t0, ri, vi, g, rider, c.tau), 1e-10);
        }
        continue;
      }
      ++hits;
      ASSERT_LT(c.tau, kNever) << "missed a contact at " << first;
      EXPECT_LE(c.tau, first) << "found after the scan's crossing";
      EXPECT_GE(c.tau, first - ds - 1e-12);
      const double gap = rider_gap(drive, t0, ri, vi, g, rider, c.tau);
      EXPECT_GE(gap, -1e-12 - 1e-14);  // the slack, plus the gap's round-off (coordinates ~3, z_w at t ~ 20): measured 4e-15
      EXPECT_LE(gap, 1e-10);
    }
  }
  EXPECT_GT(hits, 300) << "the trials must mostly meet the rider";
}

TEST(RiderRenewal, NeverLateForTheFloorsDisplacement) {
  // A rider renews its list before the floor can have carried it shell/2 = 0.3: at the renewal
  // time the displacement is at most 0.3 (within round-off) and, scanned finely, never above it
  // before; and it is not absurdly early (a quarter of the way at least; measured ≥ 0.095).
  for (const DriveShape shape : {DriveShape::biparabolic, DriveShape::sine}) {
    const Drive drive(shape, 1.0, 2.0);
    for (double t0 = 0.0; t0 < 2.0 * drive.period(); t0 += 0.037) {
      const double tau = rider_renewal_time(drive, t0, 0.3), z0 = drive.at(t0).z;
      ASSERT_GT(tau, 0.0);
      for (double s = 0.0; s < tau; s += tau / 1000) EXPECT_LE(std::fabs(drive.at(t0 + s).z - z0), 0.3 + 1e-12);
      EXPECT_GT(std::fabs(drive.at(t0 + tau).z - z0), 0.075);
    }
  }
  EXPECT_EQ(rider_renewal_time(Drive(DriveShape::none, 0.0, 0.0), 1.0, 0.3), kNever);
}

TEST(Riding, AnUndrivenColumnComesToRestInBoundedEvents) {
  const Params p = settle();
  Simulation sim(p);
  sim.advance_to(40.0);
  const Statistics s = sim.statistics();
  // Every particle rides by t = 40 (measured: all 50 by t ≈ 17), after 4.0·10⁵ events; without
  // riding the TC model's ~10/t_c per particle and t_g would be ~10⁹ by then (or the jammed row
  // stops it at t ≈ 21). 3·10⁶ leaves room for another rounding history.
  EXPECT_EQ(sim.riders(), sim.size());
  EXPECT_LT(s.events, 3'000'000u);
  EXPECT_LT(s.max_overlap, 1e-9);
  // At rest: the next 20 t_g cost only the samples.
  sim.advance_to(60.0);
  EXPECT_EQ(sim.statistics().events - s.events, sim.statistics().events_by_type[static_cast<std::size_t>(EventType::sample)] -
                                                      s.events_by_type[static_cast<std::size_t>(EventType::sample)]);
  // Energy: E(t) − E(0) = W − D + G to round-off of the sums (|E| ~ 50).
  const EnergyBudget& e = sim.statistics().energy;
  EXPECT_NEAR(sim.total_energy() - e.initial, e.wall_work - e.dissipation + e.guard_work, 1e-8);
  // A bed of 50 spheres on 25 d²: two layers. Its centre of mass lies between a square-lattice
  // pair of layers (0.5 and 1.21: 0.85) and a loose one a diameter apart (1.0) plus a little:
  // measured 1.04.
  double z = 0.0;
  for (std::size_t i = 0; i < sim.size(); ++i) z += sim.position(i).z;
  z /= static_cast<double>(sim.size());
  std::printf("[figure] riding: undriven 5x5 column, all %u riding after %llu events, <z> = %.4f\n", sim.riders(),
              static_cast<unsigned long long>(s.events), z);
  EXPECT_GT(z, 0.85);
  EXPECT_LT(z, 1.2);
}

TEST(Riding, MomentumAndEnergyBooksCloseOnADrivenBed) {
  // The built-in column at Γ = 1.2 (below the bi-parabolic lift-off π²/8): it settles and rides.
  // Over a stretch of riders and free particles: ΔP_z = floor impulse + side impulse − N g Δt, and
  // E(t) − E(0) = W − D + G. Both to round-off of sums of ~10⁶ terms of order 1.
  const Params p = default_config(std::vector<std::string>{"drive.strength=1.2", "engine.riding=true", "run.periods=6",
                                                           "run.transient_periods=0", "box.lx=5.01", "box.ly=5.01"});
  Simulation sim(p);
  sim.advance_to(10.0);
  const double p0 = momentum_z(sim), t0 = sim.time();
  const Statistics s0 = sim.statistics();
  sim.advance_to(30.0);
  const Statistics s1 = sim.statistics();
  EXPECT_GT(sim.riders(), 0u);
  EXPECT_GT(s1.rides, s0.rides);
  const double n = static_cast<double>(sim.size());
  EXPECT_NEAR(momentum_z(sim) - p0,
              (s1.floor_impulse - s0.floor_impulse) + (s1.side_impulse - s0.side_impulse) - n * p.gravity.g * (sim.time() - t0), 1e-6);
  const EnergyBudget& e = s1.energy;
  EXPECT_NEAR((sim.total_energy() - e.initial) / e.initial, (e.wall_work - e.dissipation + e.guard_work) / e.initial, 1e-10);
  EXPECT_LT(s1.max_overlap, 1e-9);
}

TEST(Riding, ACheckpointWithRidersResumesBitForBit) {
  // Halfway through the settling (riders and free particles mixed), the state is saved and
  // restored into a fresh engine; both run on and must agree exactly.
  const Params p = settle();
  Simulation a(p);
  a.advance_to(13.0);
  ASSERT_GT(a.riders(), 0u);
  ASSERT_LT(a.riders(), a.size());
  io::SectionWriter w;
  a.save_state(w);
  Simulation b(p);
  const io::SectionReader r(w.bytes().data(), w.bytes().size());
  b.restore_state(r);
  a.advance_to(30.0), b.advance_to(30.0);
  EXPECT_EQ(a.statistics().events, b.statistics().events);
  EXPECT_EQ(a.riders(), b.riders());
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a.position(i), b.position(i)) << i;
    EXPECT_EQ(a.velocity(i), b.velocity(i)) << i;
  }
  EXPECT_EQ(a.statistics().energy.dissipation, b.statistics().energy.dissipation);
  EXPECT_EQ(a.statistics().floor_impulse, b.statistics().floor_impulse);
}

TEST(Riding, ABallRidesAndLeavesWhereTheFloorFallsAwayFasterThanG) {
  // One ball on the bi-parabolic floor at Γ = 2 (α = 2g), inelastic enough to settle: it rides
  // while the floor pushes (a_w = +α) and must leave exactly at an even segment start (the floor
  // at z_w = 0 moving up at v0), as the completely inelastic ball does (physics.md §2.1).
  const Params p = parse_config(R"(
[box]
lx = 5
ly = 5
[particles]
n = 1
[drive]
amplitude = 1.0
strength = 2.0
[collision]
normal_restitution = 0.3
[wall_collision]
normal_restitution = 0.3
[run]
periods = 40
sample_interval = 0.5
[engine]
riding = true
)",
                                {}, "test");
  ParticleStates st;
  st.r = {Vec3{2.5, 2.5, 1.5}}, st.v = {Vec3{}}, st.w = {Vec3{}};
  Simulation sim(p, st);
  std::uint64_t rides = 0, leaves = 0;
  const double half = 0.5 * p.derived.period;
  for (double t = 0.0; t < 40 * p.derived.period; t += half) {
    sim.advance_to(t + half * (1.0 - 1e-9));  // just before the next segment start
    const bool riding = sim.riders() == 1;
    sim.advance_to(t + half * (1.0 + 1e-9));  // just after it
    const std::int64_t k = std::llround((t + half) / half);
    if (riding && sim.riders() == 0) {
      ++leaves;
      EXPECT_EQ(k % 2, 0) << "left at an odd segment start";
      EXPECT_NEAR(sim.velocity(0).z, sim.drive().v0(), 1e-6) << "leaves with the floor's velocity";
    }
    rides = sim.statistics().rides;
  }
  EXPECT_GT(rides, 10u);
  EXPECT_GT(leaves, 10u);
  EXPECT_EQ(sim.statistics().ride_wakes, sim.statistics().rides - sim.riders()) << "every wake-up here is a lift-off";
}

namespace {
/// A resolved config as an lfo before riding wrote it: without engine.riding, ride_speed and ride_gap.
std::string without_riding_keys(const std::string& toml) {
  std::string out, line;
  for (std::size_t a = 0, b; a < toml.size(); a = b + 1) {
    b = toml.find('\n', a);
    if (b == std::string::npos) b = toml.size();
    line = toml.substr(a, b - a);
    if (line.rfind("riding = ", 0) == 0 || line.rfind("ride_speed = ", 0) == 0 || line.rfind("ride_gap = ", 0) == 0) continue;
    out += line + "\n";
  }
  return out;
}
}  // namespace

TEST(RidingCompatibility, RidingOffKeepsTheEnsembleKeyOfRunsBeforeIt) {
  // Adding the riding keys must not split an ensemble that earlier runs began: with riding off,
  // the key is that of the resolved config without them (what lfo hashed before riding existed);
  // with riding on, the runs are another ensemble.
  const Params off = default_config();
  const std::string old_text = without_riding_keys(to_toml([&] {
    Params q = off;
    q.init.seed = 0;
    return q;
  }()));
  ASSERT_EQ(old_text.find("ride"), std::string::npos);
  EXPECT_EQ(ensemble_key(off), lfo::base::hex16(lfo::base::fnv1a(old_text)));
  EXPECT_NE(ensemble_key(default_config(std::vector<std::string>{"engine.riding=true"})), ensemble_key(off));
  EXPECT_NE(ensemble_key(default_config(std::vector<std::string>{"engine.riding=true", "engine.ride_speed=0.001"})),
            ensemble_key(default_config(std::vector<std::string>{"engine.riding=true"})));
}

TEST(RidingCompatibility, ACheckpointOfAnEarlierLfoResumes) {
  // A checkpoint whose stored config lacks the riding keys (an lfo before riding) resumes under
  // the config.toml this lfo writes, which has them at their defaults; another config is refused.
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / "lfo_riding_compat";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  const Params p = default_config(std::vector<std::string>{"run.periods=4", "run.transient_periods=0"});
  const std::string text = to_toml(p);
  Simulation a(p);
  observe::Recorder ra(p);
  a.on_sample([&ra](const Simulation& s) { ra.sample(s); });
  a.advance_to(0.5 * p.derived.t_end);
  io::write_checkpoint(dir, a, ra, 0.0, without_riding_keys(text));
  Simulation b(p);
  observe::Recorder rb(p);
  EXPECT_NO_THROW(io::read_checkpoint(dir, b, rb, text));
  b.on_sample([&rb](const Simulation& s) { rb.sample(s); });
  a.run(), b.run();
  for (std::size_t i = 0; i < a.size(); ++i) EXPECT_EQ(a.position(i), b.position(i)) << i;
  const Params q = default_config(std::vector<std::string>{"run.periods=4", "run.transient_periods=0", "drive.strength=300"});
  Simulation c(q);
  observe::Recorder rc(q);
  EXPECT_THROW(io::read_checkpoint(dir, c, rc, to_toml(q)), io::CheckpointError);
  std::filesystem::remove_all(dir);
}

TEST(RidingAuto, DecidesOnEachDriveAndRecordsTheChoice) {
  // engine.riding = "auto" (the default): on where a bed rests (no drive; Γ below 1.6 × the
  // lift-off Γ, π²/8 on the bi-parabolic floor and 1 on the sine floor), off where it flies, where
  // nothing dissipates, without a floor and with cells; true/false keep their meaning.
  const auto riding = [](const char* toml, std::vector<std::string> sets) {
    const Params p = parse_config(toml, sets, "test");
    EXPECT_TRUE(p.engine.riding_choice.automatic || sets.back().rfind("engine.riding=", 0) == 0);
    return p.engine.riding;
  };
  const char* undriven = kUndriven.c_str();  EXPECT_TRUE(riding(undriven, {"run.duration=60"}));
  EXPECT_FALSE(riding(undriven, {"engine.riding=false"}));
  EXPECT_FALSE(riding(undriven, {"collision.normal_restitution=1", "wall_collision.normal_restitution=1"}));  // elastic: never rests
  EXPECT_FALSE(riding(undriven, {"engine.neighbours=cells"}));  // riding needs lists; auto never refuses
  const std::string column_text(default_config_text());
  const char* column = column_text.c_str();  // A = 1: S = Γ
  const double lift = std::numbers::pi * std::numbers::pi / 8;
  EXPECT_TRUE(riding(column, {"drive.strength=1.2"}));
  EXPECT_TRUE(riding(column, {"drive.strength=" + std::to_string(1.6 * lift - 1e-3)}));
  EXPECT_FALSE(riding(column, {"drive.strength=" + std::to_string(1.6 * lift + 1e-3)}));
  EXPECT_FALSE(riding(column, {"drive.strength=400"}));  // the built-in column flies
  EXPECT_TRUE(riding(column, {"drive.strength=16", "engine.riding=true"}));
  EXPECT_TRUE(riding(column, {"drive.shape=sine", "drive.strength=1.55"}));
  EXPECT_FALSE(riding(column, {"drive.shape=sine", "drive.strength=1.65"}));
  // The resolved config records the decision: it runs the same engine when read back.
  const Params p = default_config(std::vector<std::string>{"drive.strength=1.2"});
  const Params q = parse_config(to_toml(p), {}, "resolved");
  EXPECT_FALSE(q.engine.riding_choice.automatic);
  EXPECT_TRUE(q.engine.riding);
  EXPECT_EQ(p, q);
  // A flying bed keeps its key and its resolved config (riding off is the engine without riding).
  EXPECT_EQ(ensemble_key(default_config()), ensemble_key(default_config(std::vector<std::string>{"engine.riding=false"})));
  EXPECT_EQ(to_toml(default_config()), to_toml(default_config(std::vector<std::string>{"engine.riding=false"})));
  EXPECT_THROW(parse_config(column, std::vector<std::string>{"engine.riding=sometimes"}, "test"), ConfigError);
}

TEST(RidingAuto, TheUndrivenColumnComesToRestByDefault) {
  // The undriven 5 × 5 column with the default config (no engine.riding key): auto turns riding
  // on, every particle rides by t = 40 in the event bound of the explicit case above.
  const Params p = parse_config(kUndriven, {}, "test");
  ASSERT_TRUE(p.engine.riding);
  Simulation sim(p);
  sim.advance_to(40.0);
  EXPECT_EQ(sim.riders(), sim.size());
  EXPECT_LT(sim.statistics().events, 3'000'000u);
}
