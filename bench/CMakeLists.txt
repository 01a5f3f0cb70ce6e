# Google Benchmark programs. Report medians (--benchmark_repetitions=10
# --benchmark_report_aggregates_only=true); docs/performance.md records the figures.
function(lfo_add_bench name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE lfo::sim lfo::model benchmark::benchmark lfo_warnings)
  lfo_enable_ipo(${name})
endfunction()
lfo_add_bench(bench_kernels bench_kernels.cpp)
lfo_add_bench(bench_engine bench_engine.cpp)
