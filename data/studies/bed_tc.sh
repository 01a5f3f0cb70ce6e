#!/usr/bin/env bash
# A bed resting on the floor part of each cycle (issue #12 item 1): the column (l_x = l_y = 5,
# F = 12, paper parameters, bi-parabolic floor) at A = 1 (folders G<Γ>_tc<t_c>) or A = 4
# (A4_G<Γ>_tc<t_c>) and Γ = 1.1 … 2.3 with the TC model's
# contact duration t_c = 1e-3 … 1e-6 (pairs and walls alike), sampled every 0.01 T: 40 periods
# after 20 for t_c ≥ 1e-4, 20 after 10 below (they cost ~N/t_c events per t_g at rest). Its cost
# per period and its physics (bed height, the phase-resolved floor stress, the flight) against
# t_c; data/studies/bed_report.py reads the folders. A run not done within CAP seconds is stopped.
#   bash data/studies/bed_tc.sh LFO_SIM OUT [JOBS=2] [CAP=900] [A=1]
set -uo pipefail
SIM=$(realpath "$1")
OUT=$2
JOBS=${3:-2}
CAP=${4:-900}
AMP=${5:-1}
PREFIX=$([ "$AMP" = 1 ] && echo "" || echo "A${AMP}_")
mkdir -p "$OUT"
run() {  # run GAMMA TC
  local d="$OUT/${PREFIX}G$1_tc$2" periods=40 transient=20 S
  S=$(awk "BEGIN{print $1 * $AMP}")
  [ -f "$d/summary.json" ] && return 0
  case $2 in 1e-5|1e-6) periods=20 transient=10 ;; esac
  timeout -s TERM "$CAP" "$SIM" run --force --quiet --out "$d" --set drive.amplitude="$AMP" --set drive.strength="$S" \
    --set collision.tc="$2" --set wall_collision.tc="$2" --set run.periods=$periods --set run.transient_periods=$transient \
    --set run.sample_interval=0.01 --set run.checkpoint_interval=0 --set output.phase=false 2>"$d.err" || echo "G=$1 tc=$2: $(cat "$d.err")"
}
export -f run
export SIM OUT CAP AMP PREFIX
# Γ = 1.1 < π²/8 rests on the floor for good: ~10/t_c events per particle and t_g (measured at
# t_c = 1e-3: 1.8·10⁷ events per period, 0.13 periods/s); it is run at t_c = 1e-3 and A = 1 only.
{ [ "$AMP" = 1 ] && echo "1.1 1e-3"; for tc in 1e-3 1e-4 1e-5 1e-6; do for G in 1.5 2 2.3; do echo "$G $tc"; done; done; } |
  xargs -P "$JOBS" -n 2 bash -c 'run "$0" "$1"'
