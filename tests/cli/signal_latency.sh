#!/usr/bin/env bash
# SIGTERM is honoured within a second however long the run's progress slices are (issue #12.2):
# a run of 10^7 transient periods has slices of 5000 T (≈ 5 s of events each), which the old loop
# finished before it looked at the flag. Exit 1, a checkpoint, and no other file left behind.
. "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
set -e
SIM=$1
WORK=$2
fresh "$WORK"
"$SIM" run --out "$WORK/long" --quiet --set run.transient_periods=1e7 --set run.periods=10 --set run.checkpoint_interval=0 &
pid=$!
sleep 1.5
t0=$(date +%s.%N)
kill -TERM "$pid"
set +e
wait "$pid"; rc=$?
set -e
t1=$(date +%s.%N)
[ "$rc" -eq 75 ] || { echo "SIGTERM: exit $rc, expected 75 (interrupted, resumable)"; exit 1; }
[ -f "$WORK/long/checkpoint.bin" ] || { echo "SIGTERM left no checkpoint"; exit 1; }
# The stop flag is read every 4096 events (milliseconds), the checkpoint of 300 particles takes
# milliseconds more; 1 s is the promise, with room for a loaded CI machine.
awk -v a="$t0" -v b="$t1" 'BEGIN { d = b - a; printf "SIGTERM honoured after %.3f s\n", d; exit !(d < 1.0) }'
ls -A "$WORK/long" | grep -q '\.tmp$' && { echo "temporary files left behind"; exit 1; }
echo "signal latency: ok"
