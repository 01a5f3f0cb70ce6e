#!/usr/bin/env bash
# Issue #24: dynamic shards and the interrupted exit status. Three processes racing over one sweep
# folder with --shard dynamic finish every run exactly once, bit for bit the one-process sweep; a
# re-submission does nothing; a walk's chains stay whole and in order; a stepped SLURM array's
# static shards are accepted; SIGTERM gives exit 75 (interrupted, resumable) from run, resume and
# sweep (static and dynamic), and the same command then finishes the work; --status reports every
# kind of run (finished, running by PID and host, failed, interrupted, pending).
. "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
SIM=$1
WORK=$2
fresh "$WORK"; cd "$WORK"
cat > spec.toml <<'SPEC'
seeds = "1-2"
[set]
run.periods = 60.0
run.transient_periods = 10.0
[grid]
drive.strength = [144.0, 400.0, 625.0]
SPEC
"$SIM" sweep spec.toml --out one --jobs 2 --quiet || fail "the one-process sweep failed"
for i in 1 2 3; do "$SIM" sweep spec.toml --out race --jobs 1 --shard dynamic > "log$i.out" 2> "log$i.txt" & done
rc=0; for j in $(jobs -p); do wait "$j" || rc=$?; done
[ "$rc" -eq 0 ] || fail "a racing process failed (exit $rc): $(cat log*.txt)"
# Every run finished once, by one of the three, and equals the one-process run.
finished=$(grep -h ": finished: " log*.txt | sed 's/: finished: .*//' | sort)
[ "$(wc -l <<<"$finished")" -eq 6 ] || fail "the racers finished $(wc -l <<<"$finished") runs, not 6: $(cat log*.txt)"
[ -z "$(uniq -d <<<"$finished")" ] || fail "a run was finished twice: $(uniq -d <<<"$finished")"
for f in $(cd one && find . -name run.h5); do
  cmp "one/$f" "race/$f" || fail "$f differs between the dynamic racers and one process"
  cmp "one/$(dirname "$f")/final_state.bin" "race/$(dirname "$f")/final_state.bin" || fail "$(dirname "$f") final state differs"
done
grep -q '"runs_finished": 6' race/sweep.json || fail "the manifest does not count 6 finished runs"
# A re-submitted task finds nothing to do and says so.
"$SIM" sweep spec.toml --out race --shard dynamic 2> again.txt >/dev/null || fail "a re-run of a finished dynamic sweep failed"
grep -q "this process ran 0 (0 finished), skipped 6 finished before" again.txt || fail "the re-run did not skip 6: $(cat again.txt)"
# A stepped array (--array=0-6:2): task 4 is shard 2 of 4 (it was refused as 4/4).
SLURM_ARRAY_TASK_ID=4 SLURM_ARRAY_TASK_MIN=0 SLURM_ARRAY_TASK_STEP=2 SLURM_ARRAY_TASK_COUNT=4 \
  "$SIM" sweep spec.toml --out stepped --quiet --shard auto 2> stepped.txt || fail "a stepped array's task was refused: $(cat stepped.txt)"
[ "$(find stepped -name run.h5 | wc -l)" -eq 1 ] || fail "shard 2/4 of 6 runs did not make 1 (unit 2 of 0-5 is 2 mod 4)"

# A walk raced by two processes: the chains stay whole and in order, the same bits as one process.
cat > walk.toml <<'SPEC'
seeds = "1-2"
[set]
run.periods = 40.0
run.transient_periods = 5.0
[walk]
key = "drive.strength"
values = [144.0, 400.0]
SPEC
"$SIM" sweep walk.toml --out walk-one --jobs 2 --quiet || fail "the one-process walk failed"
for i in 1 2; do "$SIM" sweep walk.toml --out walk-race --jobs 2 --shard dynamic 2> "walk$i.txt" >/dev/null & done
rc=0; for j in $(jobs -p); do wait "$j" || rc=$?; done
[ "$rc" -eq 0 ] || fail "a walk racer failed: $(cat walk*.txt)"
for f in $(cd walk-one && find . -name final_state.bin); do cmp "walk-one/$f" "walk-race/$f" || fail "walk $f differs"; done

# Interrupted is not failed: SIGTERM → exit 75 from every subcommand; the same command finishes.
long=(--set run.periods=20000 --set run.transient_periods=10)
term_after() {  # term_after SECONDS CMD...: run CMD, SIGTERM it after SECONDS, return its exit status
  local t=$1; shift
  "$@" 2> term.txt >/dev/null & local pid=$!
  sleep "$t"; kill -TERM "$pid"; wait "$pid"
}
term_after 1 "$SIM" run --out r "${long[@]}"; rc=$?
[ "$rc" -eq 75 ] || fail "run: SIGTERM gave exit $rc, not 75: $(cat term.txt)"
term_after 1 "$SIM" resume r; rc=$?
[ "$rc" -eq 75 ] || fail "resume: SIGTERM gave exit $rc, not 75: $(cat term.txt)"
grep -q "checkpoint written, continue with: lfo-sim resume" term.txt || fail "resume's interruption does not say how to go on: $(cat term.txt)"
cat > long.toml <<'SPEC'
seeds = "1-3"
[set]
run.periods = 20000.0
run.transient_periods = 10.0
[grid]
drive.strength = [400.0]
SPEC
term_after 1 "$SIM" sweep long.toml --out ls --jobs 2; rc=$?
[ "$rc" -eq 75 ] || fail "sweep: SIGTERM gave exit $rc, not 75: $(cat term.txt)"
term_after 1 "$SIM" sweep long.toml --out ld --jobs 2 --shard dynamic; rc=$?
[ "$rc" -eq 75 ] || fail "sweep --shard dynamic: SIGTERM gave exit $rc, not 75: $(cat term.txt)"
grep -q ": interrupted: interrupted at t = " term.txt || fail "the dynamic sweep's log does not name the interrupted runs: $(cat term.txt)"
[ "$(find ld -name checkpoint.bin | wc -l)" -ge 2 ] || fail "the interrupted dynamic sweep left no checkpoints"
# Interrupted mid-run, the same dynamic command resumes every run: the one-process bits.
cat > medium.toml <<'SPEC'
seeds = "1-2"
[set]
run.periods = 2500.0
run.transient_periods = 10.0
run.checkpoint_interval = 500.0
[grid]
drive.strength = [400.0]
SPEC
"$SIM" sweep medium.toml --out m-one --jobs 2 --quiet || fail "the one-process medium sweep failed"
term_after 0.7 "$SIM" sweep medium.toml --out m-cut --jobs 2 --shard dynamic; rc=$?
[ "$rc" -eq 75 ] || fail "the medium dynamic sweep: SIGTERM gave exit $rc, not 75: $(cat term.txt)"
"$SIM" sweep medium.toml --out m-cut --jobs 2 --shard dynamic 2> resumed.txt >/dev/null || fail "the resumed dynamic sweep failed: $(cat resumed.txt)"
grep -q ": resumed" resumed.txt || fail "the re-run resumed nothing: $(cat resumed.txt)"
for f in $(cd m-one && find . -name final_state.bin); do cmp "m-one/$f" "m-cut/$f" || fail "medium $f differs after interruption and resume"; done
# --status on a folder with every kind of run: 4 short runs finished (static shard 0/2), then of
# the 4 long ones (shard 1/2, 3 at a time, SIGTERM) one resumed in the background (running), one
# with a corrupt checkpoint resumed (failed), one interrupted and one never started (pending).
cat > st.toml <<'SPEC'
seeds = "1-4"
[set]
run.transient_periods = 10.0
[grid]
run.periods = [50.0, 20000.0]
SPEC
"$SIM" sweep st.toml --out st --shard 0/2 --quiet || fail "the short half of the status sweep failed"
term_after 1 "$SIM" sweep st.toml --out st --shard 1/2 --jobs 3; rc=$?
[ "$rc" -eq 75 ] || fail "the long half: exit $rc, not 75: $(cat term.txt)"
[ -f st/periods-20000.0/seed-0001/checkpoint.bin ] && [ -f st/periods-20000.0/seed-0002/checkpoint.bin ] &&
  [ -f st/periods-20000.0/seed-0003/checkpoint.bin ] || fail "the long half did not leave three checkpoints"
"$SIM" resume st/periods-20000.0/seed-0001 --quiet & live=$!
printf 'not a checkpoint' > st/periods-20000.0/seed-0002/checkpoint.bin
"$SIM" resume st/periods-20000.0/seed-0002 --quiet 2>/dev/null; rc=$?
[ "$rc" -eq 2 ] || fail "a corrupt checkpoint resumed with exit $rc, not 2"
wait_until 10 grep -q "^$live " st/periods-20000.0/seed-0001/.lfo-lock
"$SIM" sweep --status st --json > status.json || fail "sweep --status failed"
"$SIM" sweep --status st > status.txt || fail "sweep --status (text) failed"
kill -TERM "$live"; wait "$live"
/usr/bin/python3 - "$live" "$(hostname)" <<'PY' || fail "sweep --status --json: $(cat status.json)"
import json, sys
s = json.load(open("status.json"))
want = {"finished": 4, "running": 1, "failed": 1, "interrupted": 1, "pending": 1}
assert s["counts"] == want, s["counts"]
by = {r["dir"]: r for r in s["runs"]}
r = by["periods-20000.0/seed-0001"]
assert r["state"] == "running" and r["pid"] == sys.argv[1] and r["host"] == sys.argv[2], r
f = by["periods-20000.0/seed-0002"]
assert f["state"] == "failed" and "checkpoint" in f["error"], f
assert by["periods-20000.0/seed-0003"]["state"] == "interrupted" and by["periods-20000.0/seed-0004"]["state"] == "pending"
assert all(by[f"periods-50.0/seed-000{k}"]["wall_seconds"] > 0 for k in (1, 2, 3, 4))
PY
grep -q "failed 1 finished 4 interrupted 1 pending 1 running 1" status.txt || fail "the status line: $(cat status.txt)"
"$SIM" sweep --status nowhere 2> nowhere.txt; rc=$?
[ "$rc" -eq 2 ] && grep -q "holds no sweep (no sweep.json)" nowhere.txt || fail "--status of a folder without a sweep: exit $rc: $(cat nowhere.txt)"
echo "dynamic shards, exit statuses and --status: ok"
