#!/usr/bin/env bash
# Interleaved A/B of engine builds on this noisy machine (docs/performance.md, "How to measure"):
# runs each given bench_engine binary in turn, ROUNDS times, pinned to one core (CORE, default 0;
# as root, under SCHED_FIFO when chrt is there), and prints each benchmark's median collisions/s
# and events/s per binary, with their ranges. The machine's fast and slow phases last minutes, so
# only runs interleaved like this are compared.
#   bench/interleave.sh 3 old/bench/bench_engine build/bench/bench_engine        # the whole suite
#   FILTER='BM_ElasticHardSpheres/32000/0' bench/interleave.sh 3 A B               # one case
# The suite (issue #26): φ = 0.45 elastic spheres at N = 4000 and 32000, the column bare and with
# observers, the wide box, a rough inelastic bulk, a dilute hot gas; FILTER='Scaling' adds N = 10³…10⁶.
set -euo pipefail
if [ $# -lt 2 ]; then
  echo "usage: [FILTER=regex] [MIN_TIME=s] [CORE=n] bench/interleave.sh ROUNDS BENCH_ENGINE..." >&2
  exit 2
fi
rounds=$1
shift
filter=${FILTER:-'^BM_[A-Za-z]+/|^BM_ElasticHardSpheres/'}
out=$(mktemp)
trap 'rm -f "$out"' EXIT
pin=(taskset -c "${CORE:-0}")
if [ "$(id -u)" -eq 0 ] && command -v chrt > /dev/null; then pin=(chrt -f 50 "${pin[@]}"); fi
for r in $(seq "$rounds"); do
  for b in "$@"; do
    args=(--benchmark_filter="$filter" --benchmark_format=json)
    [ -n "${MIN_TIME:-}" ] && args+=(--benchmark_min_time="$MIN_TIME")
    "${pin[@]}" "$b" "${args[@]}" 2> /dev/null |
      /usr/bin/python3 -c "
import json, sys
for x in json.load(sys.stdin)['benchmarks']:
    print(sys.argv[1], x['name'].split('/min_time')[0], x.get('collisions_per_s', 0), x.get('events_per_s', 0))
" "$b" | tee -a "$out"
  done
done
/usr/bin/python3 - "$out" <<'PY'
import statistics, sys
runs = {}
for line in open(sys.argv[1]):
    b, name, c, e = line.split()
    runs.setdefault(name, {}).setdefault(b, []).append((float(c) / 1e6, float(e) / 1e6))
for name, by in runs.items():
    print(name)
    for b, v in by.items():
        c = [x[0] for x in v]; e = [x[1] for x in v]
        print(f"  {b}: median {statistics.median(c):.3f} M collisions/s ({min(c):.3f}-{max(c):.3f}), "
              f"{statistics.median(e):.3f} M events/s ({min(e):.3f}-{max(e):.3f}) over {len(v)} runs")
PY
