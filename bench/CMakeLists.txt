# Google Benchmark programs. Report medians (--benchmark_repetitions=10
# --benchmark_report_aggregates_only=true); docs/performance.md records the figures.
function(lfo_add_bench name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE lfo::sim lfo::model benchmark::benchmark lfo_warnings)
  lfo_enable_ipo(${name})
endfunction()
lfo_add_bench(bench_kernels bench_kernels.cpp)
lfo_add_bench(bench_engine bench_engine.cpp)
# The suite's cases build and run (not timed: a benchmark that throws at set-up went unnoticed
# for a session, after a config check tightened): every case but the 10^5-10^6 scaling and the
# shell searches, one short iteration each.
if(LFO_BUILD_TESTS)
  add_test(NAME bench.smoke COMMAND bench_engine --benchmark_filter=^BM_[A-Za-z]+/|^BM_ElasticHardSpheres/)
  set_tests_properties(bench.smoke PROPERTIES TIMEOUT 300 ENVIRONMENT LFO_BENCH_SMOKE=1)
endif()
