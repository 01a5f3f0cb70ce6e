#!/usr/bin/env bash
# Cost per period against Γ with and without riding (issue #12 item 1; docs/performance.md,
# "Riding: the cost per period against Γ"): the built-in column (5 × 5, F = 12, t_c = 1e-6, the
# bi-parabolic floor) at A = 1 and 4, Γ = 1.1 … 16, 20 periods after 10. Riding off is run from
# Γ = 1.5 up (below, the bed never leaves the floor and costs ~10/t_c events per particle and t_g:
# data/results/bed-tc.md measured 1.8·10⁷ events per period at Γ = 1.1 and t_c = 1e-3). A run not
# done within CAP seconds is stopped (its .err says so; it is not retried). Each setting also runs its transient alone
# (folder suffix _head: 10 periods and a window of 0.1), so that the report can give the cost of
# the 20 periods after the settling. data/studies/riding_report.py reads it.
#   bash data/studies/riding_cost.sh LFO_SIM OUT [JOBS=2] [CAP=600]
set -uo pipefail
SIM=$(realpath "$1")
OUT=$2
JOBS=${3:-2}
CAP=${4:-600}
mkdir -p "$OUT"
run() {  # run A GAMMA RIDING [head]
  local d="$OUT/A$1_G$2_$3${4:+_head}" S periods=20
  S=$(awk "BEGIN{print $1 * $2}")
  [ -n "${4:-}" ] && periods=0.1
  # Done, or stopped at the cap before (not retried).
  { [ -f "$d/summary.json" ] || grep -qs "interrupted" "$d.err"; } && return 0
  timeout -s TERM "$CAP" "$SIM" run --force --quiet --out "$d" --set drive.amplitude="$1" --set drive.strength="$S" \
    --set engine.riding="$3" --set run.periods=$periods --set run.transient_periods=10 --set run.sample_interval=0.05 \
    --set run.checkpoint_interval=0 --set output.phase=false 2>"$d.err" || echo "A=$1 G=$2 riding=$3 ${4:-}: $(cat "$d.err")"
}
export -f run
export SIM OUT CAP
for A in 1 4; do
  for G in 1.1 1.2 1.5 2 3 4 8 16; do
    echo "$A $G true full" "$A $G true head"
    awk "BEGIN{exit !($G >= 1.5)}" && echo "$A $G false full" "$A $G false head"
  done
done | xargs -P "$JOBS" -n 4 bash -c 'run "$0" "$1" "$2" "${3#full}"'
