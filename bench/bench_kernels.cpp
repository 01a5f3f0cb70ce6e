// Throughput of the physics kernels that run once per event or per sample.
#include <benchmark/benchmark.h>

#include <numbers>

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

BENCHMARK_MAIN();
