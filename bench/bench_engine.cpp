// Engine throughput (issue: libsim engine, "Speed"):
//  - elastic hard spheres in a periodic cube at φ = 0.45 (the community's standard EDMD benchmark),
//    collisions per second on one core, for N = 4000 and 32000 and the scaling N = 10³…10⁶;
//  - the paper's column (N = 300, A = 1, S = 400): events per second and drive periods per second.
// Run: build/bench/bench_engine --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include <cmath>
#include <numbers>
#include <string>
#include <vector>

#include "lfo/sim/config.hpp"
#include "lfo/sim/simulation.hpp"

using namespace lfo::sim;

namespace {

/// Periodic cube of N smooth elastic spheres at packing fraction φ, no gravity; the lattice
/// spacing is the largest simple-cubic one that holds N (it melts within a few collisions).
Params hard_spheres(std::int64_t n, double phi) {
  const std::vector<std::string> smooth{"particles.rough=false"};
  return parse_config(bulk_config_toml(n, phi) + "[collision]\nnormal_restitution=1.0\nfriction=0.0\ntc=0.0\n[run]\nduration=1e9\nsample_interval=1e9\n",
                      smooth, "bench");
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
  const std::uint64_t c0 = sim.statistics().pair_collisions, e0 = sim.statistics().events;
  for (auto _ : state) sim.advance_to(sim.time() + 0.02);  // ≈ 0.6 collisions per particle
  const double coll = static_cast<double>(sim.statistics().pair_collisions - c0);
  state.counters["collisions_per_s"] = benchmark::Counter(coll, benchmark::Counter::kIsRate);
  state.counters["events_per_s"] =
      benchmark::Counter(static_cast<double>(sim.statistics().events - e0), benchmark::Counter::kIsRate);
  state.counters["bytes_per_particle"] = static_cast<double>(sim.memory_bytes()) / static_cast<double>(n);
}
// Args: N, neighbour-list shell in 0.01 d (0: default; -1: cells).
BENCHMARK(BM_ElasticHardSpheres)->Args({4000, 0})->Args({32000, 0})->Unit(benchmark::kMillisecond)->MinTime(3.0);
BENCHMARK(BM_ElasticHardSpheres)->Name("BM_ElasticHardSpheres_Search")->Args({4000, -1})->Args({4000, 30})->Args({4000, 40})
    ->Args({4000, 50})->Args({4000, 60})->Args({4000, 70})->Unit(benchmark::kMillisecond)->MinTime(2.0);
BENCHMARK(BM_ElasticHardSpheres)->Name("BM_ElasticHardSpheres_Scaling")->Args({1000, 0})->Args({10000, 0})->Args({100000, 0})
    ->Args({1000000, 0})->Unit(benchmark::kMillisecond)->MinTime(3.0);

void BM_Column(benchmark::State& state) {
  // The default column (data/configs/column.toml): N = 300, A = 1, S = 400, paper parameters.
  // Arg: neighbour-list shell in units of 0.01 d (0: the config's, 0.7; -1: cells).
  std::vector<std::string> sets;
  if (state.range(0) > 0) sets.push_back("engine.neighbour_shell=" + std::to_string(0.01 * static_cast<double>(state.range(0))));
  if (state.range(0) < 0) sets.push_back("engine.neighbours=cells");
  const Params p = default_config(sets);
  Simulation sim(p);
  sim.advance_to(200 * p.derived.period);  // past the fall of the initial lattice
  const std::uint64_t e0 = sim.statistics().events;
  const double t0 = sim.time();
  for (auto _ : state) sim.advance_to(sim.time() + p.derived.period);
  state.counters["events_per_s"] =
      benchmark::Counter(static_cast<double>(sim.statistics().events - e0), benchmark::Counter::kIsRate);
  state.counters["periods_per_s"] = benchmark::Counter((sim.time() - t0) / p.derived.period, benchmark::Counter::kIsRate);
}
BENCHMARK(BM_Column)->Arg(0)->Unit(benchmark::kMillisecond)->MinTime(3.0);
BENCHMARK(BM_Column)->Name("BM_Column_Search")->Arg(-1)->Arg(30)->Arg(50)->Arg(60)->Arg(80)->Unit(benchmark::kMillisecond)->MinTime(2.0);

}  // namespace

BENCHMARK_MAIN();
