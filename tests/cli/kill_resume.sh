#!/usr/bin/env bash
# A run killed with SIGKILL at some moment and resumed gives bitwise the same run.h5 (z_cm series
# and every profile) and final state as a run never interrupted; the checkpoint is then removed.
. "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
set -e
SIM=$1
WORK=$2
fresh "$WORK"
args=(run --set run.periods=1500 --set run.transient_periods=50 --set run.checkpoint_interval=10 --quiet)
"$SIM" "${args[@]}" --out "$WORK/whole"
for delay in 0.3 1.2; do
  "$SIM" "${args[@]}" --out "$WORK/killed" --force &
  pid=$!
  sleep "$delay"
  kill -9 "$pid" 2>/dev/null || true
  wait "$pid" 2>/dev/null || true
  if [ -f "$WORK/killed/summary.json" ]; then echo "run finished before the kill; use a longer run"; exit 1; fi
  [ -f "$WORK/killed/checkpoint.bin" ] || { echo "no checkpoint after ${delay}s"; exit 1; }
  "$SIM" resume "$WORK/killed" --quiet
  cmp "$WORK/whole/run.h5" "$WORK/killed/run.h5"
  cmp <(grep -vE 'wall_seconds|per_second' "$WORK/whole/summary.json") <(grep -vE 'wall_seconds|per_second' "$WORK/killed/summary.json")
  [ ! -f "$WORK/killed/checkpoint.bin" ] || { echo "checkpoint left behind"; exit 1; }
done
# SIGTERM: the run writes a checkpoint, says how to resume and exits with 75 (interrupted, resumable); resuming completes it.
"$SIM" "${args[@]}" --out "$WORK/term" &
pid=$!
sleep 0.6
kill -TERM "$pid"
set +e
wait "$pid"; rc=$?
set -e
[ "$rc" -eq 75 ] || { echo "SIGTERM: exit $rc, expected 75 (interrupted, resumable)"; exit 1; }
[ -f "$WORK/term/checkpoint.bin" ] || { echo "SIGTERM left no checkpoint"; exit 1; }
"$SIM" resume "$WORK/term" --quiet
cmp "$WORK/whole/run.h5" "$WORK/term/run.h5"
# Resuming a finished run is bad input (exit 2).
set +e
"$SIM" resume "$WORK/killed" 2>/dev/null; rc=$?
set -e
[ "$rc" -eq 2 ] || { echo "resume of a finished run: exit $rc"; exit 1; }
echo "kill-and-resume: identical"
