// Engine throughput (issue: libsim engine, "Speed"):
//  - elastic hard spheres in a periodic cube at φ = 0.45 (the community's standard EDMD benchmark),
//    collisions per second on one core, for N = 4000 and 32000 and the scaling N = 10³…10⁶;
//  - the paper's column (N = 300, A = 1, S = 400): events per second and drive periods per second,
//    bare (BM_Column) and with the run folder's observers (BM_ColumnObserved);
//  - the paper's quasi-2-D box (l_x = 100, l_y = 5, N = 6000, A = 4, S = 100) with observers;
//  - a rough inelastic bulk (e_n = 0.95, μ = 0.1) and a dilute hot gas (φ = 0.05), N = 4000.
// Every case reports collisions/s, events/s and bytes per particle (issue #26's suite;
// bench/interleave.sh compares two builds over all of them).
// Run: build/bench/bench_engine --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdlib>
#include <numbers>
#include <string>
#include <vector>

#include "lfo/sim/config.hpp"
#include "lfo/sim/observe/recorder.hpp"
#include "lfo/sim/simulation.hpp"

using namespace lfo::sim;

namespace {

/// bench.smoke (ctest) sets LFO_BENCH_SMOKE: every case then runs for a moment only (a registered
/// MinTime overrides --benchmark_min_time).
double min_time(double seconds) { return std::getenv("LFO_BENCH_SMOKE") ? 0.01 : seconds; }

/// Periodic cube of N smooth elastic spheres at packing fraction φ, no gravity; the lattice
/// spacing is the largest simple-cubic one that holds N (it melts within a few collisions).
Params hard_spheres(std::int64_t n, double phi) {
  const std::vector<std::string> smooth{"particles.rough=false"};
  return parse_config(bulk_config_toml(n, phi) + "[collision]\nnormal_restitution=1.0\nfriction=0.0\ntc=0.0\n[run]\nduration=1e9\nsample_interval=1e9\ncheckpoint_interval=0\n",
                      smooth, "bench");
}

/// The counters every case of the suite reports (issue #26): collisions/s, events/s, periods/s
/// when driven, and the engine's bytes per particle.
void report(benchmark::State& state, const Simulation& sim, const Statistics& at_start, double t0, double period) {
  const Statistics& s = sim.statistics();
  state.counters["collisions_per_s"] = benchmark::Counter(static_cast<double>(s.collisions() - at_start.collisions()), benchmark::Counter::kIsRate);
  state.counters["events_per_s"] = benchmark::Counter(static_cast<double>(s.events - at_start.events), benchmark::Counter::kIsRate);
  if (period > 0) state.counters["periods_per_s"] = benchmark::Counter((sim.time() - t0) / period, benchmark::Counter::kIsRate);
  const double n = static_cast<double>(sim.size());
  state.counters["bytes_per_particle"] = static_cast<double>(sim.memory_bytes()) / n;
  // Where the bytes go (issue #26's memory target), per particle.
  const MemoryUse m = sim.memory_use();
  state.counters["B_lists"] = static_cast<double>(m.lists) / n;
  state.counters["B_calendar"] = static_cast<double>(m.calendar) / n;
  state.counters["B_particles"] = static_cast<double>(m.kinematics + m.bookkeeping + m.spins) / n;
}

void BM_ElasticHardSpheres(benchmark::State& state) {
  const std::int64_t n = state.range(0);
  Params p = hard_spheres(n, 0.45);
  if (state.range(1) > 0) p.engine.neighbour_shell = 0.01 * static_cast<double>(state.range(1));
  if (state.range(1) < 0) p.engine.neighbours = NeighbourSearch::cells;
  Simulation sim(p);
  // Equilibrate: ~20 collisions per particle melt the lattice (5 for N > 32000, to keep the
  // scaling runs short; the lattice melts within a few).
  const std::int64_t per = n > 32000 ? 5 : 20;
  while (sim.statistics().pair_collisions < static_cast<std::uint64_t>(per * n)) sim.advance_to(sim.time() + 0.05);
  const Statistics s0 = sim.statistics();
  for (auto _ : state) sim.advance_to(sim.time() + 0.02);  // ≈ 0.6 collisions per particle
  report(state, sim, s0, 0.0, 0.0);
}
// Args: N, neighbour-list shell in 0.01 d (0: default; -1: cells).
BENCHMARK(BM_ElasticHardSpheres)->Args({4000, 0})->Args({32000, 0})->Unit(benchmark::kMillisecond)->MinTime(min_time(3.0));
BENCHMARK(BM_ElasticHardSpheres)->Name("BM_ElasticHardSpheres_Search")->Args({4000, -1})->Args({4000, 30})->Args({4000, 40})
    ->Args({4000, 50})->Args({4000, 60})->Args({4000, 70})->Unit(benchmark::kMillisecond)->MinTime(min_time(2.0));
BENCHMARK(BM_ElasticHardSpheres)->Name("BM_ElasticHardSpheres_Scaling")->Args({1000, 0})->Args({10000, 0})->Args({100000, 0})
    ->Args({1000000, 0})->Unit(benchmark::kMillisecond)->MinTime(min_time(3.0));

void BM_Column(benchmark::State& state) {
  // The default column (data/configs/column.toml): N = 300, A = 1, S = 400, paper parameters.
  // Arg: neighbour-list shell in units of 0.01 d (0: the config's, 0.7; -1: cells).
  std::vector<std::string> sets;
  if (state.range(0) > 0) sets.push_back("engine.neighbour_shell=" + std::to_string(0.01 * static_cast<double>(state.range(0))));
  if (state.range(0) < 0) sets.push_back("engine.neighbours=cells");
  const Params p = default_config(sets);
  Simulation sim(p);
  sim.advance_to(200 * p.derived.period);  // past the fall of the initial lattice
  const Statistics s0 = sim.statistics();
  const double t0 = sim.time();
  for (auto _ : state) sim.advance_to(sim.time() + p.derived.period);
  report(state, sim, s0, t0, p.derived.period);
}
BENCHMARK(BM_Column)->Arg(0)->Unit(benchmark::kMillisecond)->MinTime(min_time(3.0));
BENCHMARK(BM_Column)->Name("BM_Column_Search")->Arg(-1)->Arg(30)->Arg(50)->Arg(60)->Arg(80)->Unit(benchmark::kMillisecond)->MinTime(min_time(2.0));


/// A driven box with the run folder's observers on (lfo-sim run's sampling: series, profiles,
/// moments, floor stress, fields and the phase observer when the config has them), timed after
/// `settle` periods, one period per iteration.
void driven_with_observers(benchmark::State& state, const std::vector<std::string>& sets, double settle) {
  const Params p = default_config(sets);
  Simulation sim(p);
  observe::Recorder rec(p);
  sim.on_sample([&rec](const Simulation& s) { rec.sample(s); });
  sim.advance_to(settle * p.derived.period);
  const Statistics s0 = sim.statistics();
  const double t0 = sim.time();
  for (auto _ : state) sim.advance_to(sim.time() + p.derived.period);
  report(state, sim, s0, t0, p.derived.period);
}

void BM_ColumnObserved(benchmark::State& state) {
  // The paper's column (N = 300, A = 1, S = 400) as lfo-sim runs it, sampling from t = 0.
  driven_with_observers(state, {"run.transient_periods=0.0", "run.periods=100000.0"}, 200);
}
BENCHMARK(BM_ColumnObserved)->Unit(benchmark::kMillisecond)->MinTime(min_time(3.0));

void BM_WideBox(benchmark::State& state) {
  // The paper's quasi-2-D comparison box (data/studies/phase-a4-wide-quick.toml): l_x = 100,
  // l_y = 5, F = 12 (N = 6000), A = 4, S = 100, observers on (phase observer included).
  driven_with_observers(state, {"drive.amplitude=4.0", "box.lx=100.0", "box.ly=5.0", "particles.filling=12.0", "drive.strength=100.0",
                                "run.transient_periods=0.0", "run.periods=100000.0", "output.phase_window=50.0"},
                        30);
}
BENCHMARK(BM_WideBox)->Unit(benchmark::kMillisecond)->MinTime(min_time(5.0));

/// A periodic cube of N rough spheres at packing fraction φ, no gravity: `sets` choose the
/// collision law. Timed after 10 collisions per particle.
void bulk(benchmark::State& state, double phi, const std::vector<std::string>& sets) {
  const std::int64_t n = state.range(0);
  const Params p = parse_config(bulk_config_toml(n, phi) + "[run]\nduration=1e9\nsample_interval=1e9\ncheckpoint_interval=0\n", sets, "bench");
  Simulation sim(p);
  while (sim.statistics().pair_collisions < static_cast<std::uint64_t>(10 * n)) sim.advance_to(sim.time() + 0.05);
  const Statistics s0 = sim.statistics();
  // One iteration: N/10 pair collisions (a cooling bulk's rate per t_g falls; per collision it does not).
  for (auto _ : state)
    for (const std::uint64_t to = sim.statistics().pair_collisions + static_cast<std::uint64_t>(n / 10); sim.statistics().pair_collisions < to;)
      sim.advance_to(sim.next_event_time());
  report(state, sim, s0, 0.0, 0.0);
}

void BM_RoughInelasticBulk(benchmark::State& state) {
  // e_n = 0.95, μ = 0.1, β0 = 0.95, the paper's TC: a cooling dense bulk (its collision rate per
  // t_g falls as it cools; the rate per second of computing is what is measured).
  bulk(state, 0.45, {"particles.rough=true", "collision.normal_restitution=0.95", "collision.friction=0.1", "collision.tangential_restitution=0.95",
                     "collision.tc=1e-6"});
}
BENCHMARK(BM_RoughInelasticBulk)->Arg(4000)->Unit(benchmark::kMillisecond)->MinTime(min_time(3.0));

void BM_DiluteHotGas(benchmark::State& state) {
  // Elastic smooth spheres at φ = 0.05: long flights, few neighbours, many list renewals.
  bulk(state, 0.05, {"particles.rough=false", "collision.normal_restitution=1.0", "collision.friction=0.0", "collision.tc=0.0"});
}
BENCHMARK(BM_DiluteHotGas)->Arg(4000)->Unit(benchmark::kMillisecond)->MinTime(min_time(3.0));

}  // namespace

BENCHMARK_MAIN();
