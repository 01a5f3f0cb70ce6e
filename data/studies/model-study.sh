#!/usr/bin/env bash
# The model study of issue #11 (docs/models-vs-simulation.md): ensembles of 5×5 columns over
# A × S, fillings, sensitivity variants and hold-out columns the cushion model was not tuned on;
# then `lfo-model fit` on every ensemble and the report with its figures.
#
#   data/studies/model-study.sh [--out runs/model-study] [--jobs 2] [--build build] [--report-only]
#
# Resumable: a finished run (run.h5) is skipped, an interrupted one (checkpoint.bin) resumed, any
# other folder started afresh. Kill it at any moment and run the same command again.
# Run time on the project's 2-core machine: 27 min of simulation with --jobs 1 (measured 2026-12-14:
# 100 runs of 5–53 s, 1637 s in all; F = 20 and the A = 0.4 low-S points dominate), ~15 min with --jobs 2.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
top=$(cd "$here/../.." && pwd)
out=runs/model-study
jobs=$(nproc)
build="$top/build"
report_only=0
while [ $# -gt 0 ]; do
  case "$1" in
    --out) out=$2; shift 2 ;;
    --jobs) jobs=$2; shift 2 ;;
    --build) build=$2; shift 2 ;;
    --report-only) report_only=1; shift ;;
    -h|--help) sed -n 2,12p "$0"; exit 0 ;;
    *) echo "model-study.sh: unknown argument '$1' (allowed: --out DIR, --jobs N, --build DIR, --report-only)" >&2; exit 2 ;;
  esac
done
sim=${LFO_SIM:-$build/tools/lfo-sim}
model=${LFO_MODEL:-$build/tools/lfo-model}
[ -x "$sim" ] || { echo "model-study.sh: no lfo-sim at $sim (build first, or --build DIR)" >&2; exit 2; }
mkdir -p "$out"

# name | seeds | periods | transient periods | overrides of the built-in column (A = 1, S = 400, F = 12)
points() {
  for S in 64 144 256 400 1000; do
    echo "A1-S$S|6|5000|500|drive.amplitude=1.0 drive.strength=$S"
    echo "A0.4-S$S|6|12500|1000|drive.amplitude=0.4 drive.strength=$S"
  done
  for F in 8 20; do echo "A1-S400-F$F|4|5000|500|particles.filling=$F"; done
  echo "A1-S400-sine|4|5000|500|drive.shape=\"sine\""
  echo "A1-S400-smooth-walls|4|5000|500|wall_collision.friction=0.0"
  echo "A1-S400-e0.90|4|5000|500|collision.normal_restitution=0.90"
  echo "A1-S400-e0.97|4|5000|500|collision.normal_restitution=0.97"
  echo "A1-S400-tc1e-4|4|5000|500|collision.tc=1e-4"
  # Hold-out columns (not used to find the cushion model): a larger amplitude and a wider box.
  echo "A4-S400|4|4000|500|drive.amplitude=4.0 drive.strength=400"
  echo "A4-S1000|4|4000|500|drive.amplitude=4.0 drive.strength=1000"
  echo "A1-S400-lx10|4|5000|500|box.lx=10.0"
}

# One line per run: point dir, seed, periods, transient, overrides.
tasks() {
  points | while IFS='|' read -r name seeds periods transient sets; do
    for s in $(seq 1 "$seeds"); do echo "$out/$name/seed-$(printf %04d "$s")|$s|$periods|$transient|$sets"; done
  done
}

run_one() {  # dir|seed|periods|transient|sets
  IFS='|' read -r dir seed periods transient sets <<<"$1"
  [ -f "$dir/run.h5" ] && return 0
  if [ -f "$dir/checkpoint.bin" ]; then
    "$sim" resume "$dir" --quiet && return 0
  fi
  local args=()
  for kv in $sets; do args+=(--set "$kv"); done
  "$sim" run --out "$dir" --force --quiet --seed "$seed" --set run.periods="$periods" \
    --set run.transient_periods="$transient" --set run.checkpoint_interval=500 "${args[@]}"
}
export -f run_one
export sim

if [ "$report_only" = 0 ]; then
  n=$(tasks | wc -l)
  echo "model-study: $n runs into $out with $jobs jobs" >&2
  tasks | xargs -d '\n' -P "$jobs" -I{} bash -c 'run_one "$1" || echo "model-study: run $1 failed" >&2' _ {}
fi
/usr/bin/python3 "$here/model_study_report.py" --study "$out" --lfo-model "$model" --docs "$top/docs"
