#!/usr/bin/env bash
# Interleaved A/B of engine builds on this noisy machine (docs/performance.md, "How to measure"):
# runs each given bench_engine binary in turn, ROUNDS times, pinned to core 0, and prints every
# run's collisions/s and each binary's median. The machine's fast and slow phases last minutes,
# so only runs interleaved like this are compared.
#   bench/interleave.sh 'BM_ElasticHardSpheres/32000/0' 3 old/bench/bench_engine build/bench/bench_engine
set -euo pipefail
if [ $# -lt 3 ]; then
  echo "usage: bench/interleave.sh FILTER ROUNDS BENCH_ENGINE..." >&2
  exit 2
fi
filter=$1 rounds=$2
shift 2
out=$(mktemp)
trap 'rm -f "$out"' EXIT
for r in $(seq "$rounds"); do
  for b in "$@"; do
    rate=$(taskset -c "${CORE:-0}" "$b" --benchmark_filter="$filter" --benchmark_min_time="${MIN_TIME:-2}" 2>/dev/null |
           grep -o 'collisions_per_s=[0-9.]*[kM]\?' | head -1 | cut -d= -f2)
    echo "$b $rate" | tee -a "$out"
  done
done
/usr/bin/python3 - "$out" <<'PY'
import statistics, sys
runs = {}
for line in open(sys.argv[1]):
    b, v = line.split()
    scale = {'k': 1e3, 'M': 1e6}.get(v[-1], 1.0)
    runs.setdefault(b, []).append(float(v.rstrip('kM')) * scale / 1e6)
for b, v in runs.items():
    print(f"{b}: median {statistics.median(v):.3f} M collisions/s over {len(v)} runs ({min(v):.3f}-{max(v):.3f})")
PY
