#!/usr/bin/env bash
# The engine's cost per drive period against Γ (issue #12 item 1; docs/performance.md): the column
# (l_x = l_y = 5, F = 12, paper parameters) at A = 1 and 4, Γ = S/A from 1.1 to 16, 20 periods
# after 10 from the lattice. Events per period are the machine-independent cost; wall seconds are
# this machine's (on an idle machine; PIN="nice -n -10 taskset -c 0" puts each run on core 0 ahead of
# niced work. Not chrt -f: a real-time run pinned to one core starves its own signal handler, so the
# SIGTERM of the cap is never acted on).
# A run that has not finished within CAP seconds is stopped (SIGTERM checkpoints it) and reported
# with how far it got.
#   PIN="nice -n -10 taskset -c 0" bash bench/cost_vs_gamma.sh build/tools/lfo-sim [CAP=60] [WORK=/tmp/lfo-cost]
set -uo pipefail
SIM=$(realpath "$1")
CAP=${2:-60}
WORK=${3:-/tmp/lfo-cost}
rm -rf "$WORK"; mkdir -p "$WORK"; cd "$WORK"
echo "A,Gamma,S,finished,periods,events,events_per_period,wall_seconds,periods_per_second"
for A in 1 4; do
  for G in 1.1 1.5 2 2.5 3 4 6 8 12 16; do
    S=$(awk "BEGIN{print $G * $A}")
    d=A${A}_G$G
    timeout -s TERM "$CAP" ${PIN:-} "$SIM" run --out "$d" --set drive.amplitude=$A --set drive.strength=$S --set run.periods=20 \
      --set run.transient_periods=10 --set run.checkpoint_interval=0 --set output.phase=false --set output.fields=false --quiet 2>"$d.err"
    if [ -f "$d/summary.json" ]; then
      /usr/bin/python3 - "$d/summary.json" "$A" "$G" "$S" <<'PY'
import json, sys
s = json.load(open(sys.argv[1]))
p = s["sim_periods"]
print(f"{sys.argv[2]},{sys.argv[3]},{sys.argv[4]},yes,{p:.0f},{s['events']},{s['events']/p:.4g},{s['wall_seconds']:.3g},{p/s['wall_seconds']:.4g}")
PY
    else
      # How far it got: "interrupted at t = X t_g"; T = 2π/ω with ω = √(Γ g/A).
      t=$(sed -n 's/.*interrupted at t = \([0-9.e+-]*\) t_g.*/\1/p' "$d.err")
      per=$(awk "BEGIN{T = 2 * 3.141592653589793 / sqrt($G / $A); printf \"%.3g\", ${t:-0} / T}")
      echo "$A,$G,$S,no (stopped after $CAP s),$per,,,$CAP,$(awk "BEGIN{printf \"%.3g\", $per / $CAP}")"
    fi
  done
done
