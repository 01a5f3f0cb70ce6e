#!/usr/bin/env bash
# Issue #12.4 and #12.5: one writer per run folder (a second is refused with exit 2 naming the live
# PID), duplicate seeds refused, and `lfo-sim resume ENSEMBLE_DIR` finishing every unfinished
# member — from its checkpoint, or from the start when it never checkpointed — bit for bit as
# uninterrupted runs, leaving finished members alone.
. "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
set -e
SIM=$1
WORK=$2
fresh "$WORK"
short=(--quiet --set run.periods=300 --set run.transient_periods=20 --set run.checkpoint_interval=50)
expect_rc() {  # expected-rc needle command...
  local want=$1 needle=$2; shift 2
  set +e; out=$("$@" 2>&1); rc=$?; set -e
  [ "$rc" -eq "$want" ] || { echo "exit $rc (expected $want): $*: $out"; exit 1; }
  [ -z "$needle" ] || grep -qF -- "$needle" <<<"$out" || { echo "no '$needle' in: $out"; exit 1; }
}

# Two writers: a live run holds the folder.
"$SIM" run --out "$WORK/live" --quiet --set run.periods=100000 --set run.checkpoint_interval=0 &
pid=$!
wait_until 10 test -f "$WORK/live/config.toml" || true  # (the refusals below say what is wrong)
sleep 0.3
expect_rc 2 "PID $pid" "$SIM" run --out "$WORK/live" --force "${short[@]}"
expect_rc 2 "PID $pid" "$SIM" resume "$WORK/live"
grep -q "^periods = 1e+05" "$WORK/live/config.toml" || { echo "the refused writer touched config.toml"; exit 1; }
kill -TERM "$pid"; wait "$pid" || true
expect_rc 2 "seed 1 is given twice" "$SIM" run --out "$WORK/dup" --seeds 1,2,1 "${short[@]}"
[ ! -e "$WORK/dup" ] || { echo "refused --seeds left a folder"; exit 1; }

# An interrupted ensemble: members 1–2 finished, 3 killed mid-run, 4 never checkpointed.
"$SIM" run --out "$WORK/e" --seeds 1-2 --jobs 2 "${short[@]}"
"$SIM" run --out "$WORK/ref" --seeds 3-4 --jobs 2 "${short[@]}"
"$SIM" run --out "$WORK/e" --seeds 3 "${short[@]}" --set run.periods=300 &
pid=$!
wait_until 10 test -f "$WORK/e/seed-0003/checkpoint.bin" || true
kill -9 "$pid"; wait "$pid" 2>/dev/null || true
[ -f "$WORK/e/seed-0003/checkpoint.bin" ] || { echo "member 3 has no checkpoint to resume from"; exit 1; }
mkdir -p "$WORK/e/seed-0004"
cp "$WORK/ref/seed-0004/config.toml" "$WORK/e/seed-0004/config.toml"
stamp=$(stat -c %Y.%s "$WORK/e/seed-0001/run.h5")
sleep 1.1
"$SIM" resume "$WORK/e" --jobs 2 --quiet
[ "$(stat -c %Y.%s "$WORK/e/seed-0001/run.h5")" = "$stamp" ] || { echo "a finished member was redone"; exit 1; }
for s in 3 4; do
  cmp "$WORK/ref/seed-000$s/run.h5" "$WORK/e/seed-000$s/run.h5"
  [ ! -f "$WORK/e/seed-000$s/checkpoint.bin" ] || { echo "member $s left its checkpoint"; exit 1; }
done
expect_rc 2 "all 4 members have finished" "$SIM" resume "$WORK/e"
# A single run stopped before its first checkpoint restarts the same way.
mkdir -p "$WORK/single"
cp "$WORK/ref/seed-0004/config.toml" "$WORK/single/config.toml"
"$SIM" resume "$WORK/single" --quiet
cmp "$WORK/ref/seed-0004/run.h5" "$WORK/single/run.h5"
# --force clears a dead writer's temporary files.
touch "$WORK/single/.run.h5.tmp"
"$SIM" run --out "$WORK/single" --force "${short[@]}"
[ ! -e "$WORK/single/.run.h5.tmp" ] || { echo "--force left a stale temporary file"; exit 1; }
echo "writers and ensembles: ok"
