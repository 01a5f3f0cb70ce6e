// Throughput of the physics kernels that run once per event or per sample.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cstdint>
#include <numbers>
#include <random>
#include <vector>

#include "lfo/sim/drive.hpp"

using namespace lfo::sim;

// Wall state per segment (physics.md §2): the bi-parabolic law is a few multiplications, the sine
// law two transcendental calls; the counter-based segment form avoids any fmod.
static void BM_WallLaw(benchmark::State& state) {
  const Drive d(static_cast<DriveShape>(state.range(0)), 1.0, 20.0);
  std::int64_t k = 0;
  double s = 0.0, acc = 0.0;
  for (auto _ : state) {
    const WallState w = d.in_segment(k, s);
    acc += w.z + w.v;
    s += 1e-3;
    if (s >= d.half_period()) s -= d.half_period(), ++k;
    benchmark::DoNotOptimize(acc);
  }
  state.SetItemsProcessed(state.iterations());
  state.SetLabel(state.range(0) == 0 ? "biparabolic" : "sine");
}
BENCHMARK(BM_WallLaw)->Arg(static_cast<int>(DriveShape::biparabolic))->Arg(static_cast<int>(DriveShape::sine));

// The machine's memory latency against the working set: a pointer chase through one 64-byte
// record per step in a random cyclic order (each load's address comes from the previous load, so
// nothing overlaps). The engine's cost per event against N follows these steps: its state is
// ~360 B per particle, and an event reads a few dozen records of a random neighbourhood.
static void BM_MemoryLatency(benchmark::State& state) {
  struct alignas(64) Record {
    std::uint64_t next;
    double pad[7];
  };
  const auto n = static_cast<std::size_t>(state.range(0)) * 1024 / sizeof(Record);
  std::vector<Record> v(n);
  std::vector<std::uint64_t> order(n);
  for (std::size_t k = 0; k < n; ++k) order[k] = k;
  std::shuffle(order.begin(), order.end(), std::mt19937_64(1));
  for (std::size_t k = 0; k < n; ++k) v[order[k]].next = order[(k + 1) % n];
  std::uint64_t at = order[0];
  for (auto _ : state) {
    for (int k = 0; k < 256; ++k) at = v[at].next;
    benchmark::DoNotOptimize(at);
  }
  // Seconds per load (printed with an SI prefix: "15n" is 15 ns).
  state.counters["latency"] = benchmark::Counter(256.0, benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}
// The same records read at independent random places (the addresses come from a precomputed
// table): the out-of-order core overlaps these misses, so the time per load is far below the
// latency — the difference is what the engine gains where its loads do not depend on each other.
static void BM_MemoryIndependentLoads(benchmark::State& state) {
  struct alignas(64) Record {
    double value;
    double pad[7];
  };
  const auto n = static_cast<std::size_t>(state.range(0)) * 1024 / sizeof(Record);
  std::vector<Record> v(n, Record{1.0, {}});
  std::vector<std::uint32_t> at(1u << 16);
  std::mt19937_64 rng(1);
  for (auto& a : at) a = static_cast<std::uint32_t>(rng() % n);
  double sum = 0.0;
  std::size_t k = 0;
  for (auto _ : state) {
    for (int m = 0; m < 256; ++m, ++k) sum += v[at[k & (at.size() - 1)]].value;
    benchmark::DoNotOptimize(sum);
  }
  state.counters["time_per_load"] = benchmark::Counter(256.0, benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}
// Working sets in KiB: L1, L2, then the engine's state at N ≈ 3·10³, 10⁴, 3·10⁴, 10⁵, 10⁶.
BENCHMARK(BM_MemoryLatency)->Arg(32)->Arg(512)->Arg(1024)->Arg(2048)->Arg(4096)->Arg(12288)->Arg(36864)->Arg(360000)->MinTime(0.5);
BENCHMARK(BM_MemoryIndependentLoads)->Arg(2048)->Arg(12288)->Arg(360000)->MinTime(0.5);

BENCHMARK_MAIN();
