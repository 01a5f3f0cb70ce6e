#!/usr/bin/env bash
# A sweep split over processes (--shard I/N, --shard auto in a SLURM array task): three shards
# run at once into one folder give the same run folders bit for bit as one process, and the
# manifest counts every run; a walk's chains stay whole; bad shards exit 2 naming --shard.
. "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
SIM=$1
WORK=$2
fresh "$WORK"; cd "$WORK"
cat > spec.toml <<'SPEC'
seeds = "1-2"
[set]
run.periods = 100.0
run.transient_periods = 10.0
[grid]
drive.strength = [144.0, 400.0, 625.0]
SPEC
"$SIM" sweep spec.toml --out whole --jobs 2 --quiet || fail "the sweep failed"
for i in 0 1 2; do "$SIM" sweep spec.toml --out shards --jobs 1 --quiet --shard "$i/3" & done
wait || true
n=$(find shards -name run.h5 | wc -l)
[ "$n" -eq 6 ] || fail "three shards made $n runs, not 6"
for f in $(cd whole && find . -name run.h5); do cmp "whole/$f" "shards/$f" || fail "$f differs between the shards and one process"; done
# The manifest counts every run once the last shard has written it (a re-run refreshes it).
"$SIM" sweep spec.toml --out shards --quiet --shard 0/3 || fail "re-running a finished shard failed"
grep -q '"runs_finished": 6' shards/sweep.json || fail "the manifest does not count 6 finished runs"
[ -z "$(find shards -name '*.tmp')" ] || fail "temporary files left behind"
# A SLURM array task: task 7 of an array 5-7 is shard 2/3.
SLURM_ARRAY_TASK_ID=7 SLURM_ARRAY_TASK_MIN=5 SLURM_ARRAY_TASK_COUNT=3 "$SIM" sweep spec.toml --out auto --quiet --shard auto 2> auto.txt ||
  fail "--shard auto failed: $(cat auto.txt)"
[ "$(find auto -name run.h5 | wc -l)" -eq 2 ] || fail "shard 2/3 of 6 runs did not make 2"
# A walk: a shard takes whole chains (one seed's steps, in order), never a step without its start.
cat > walk.toml <<'SPEC'
seeds = [1, 2]
[set]
run.periods = 40.0
run.transient_periods = 5.0
[walk]
key = "drive.strength"
values = [300.0, 100.0, 200.0]
direction = "up"
SPEC
"$SIM" sweep walk.toml --out walk --quiet --shard 1/2 || fail "shard 1/2 of a walk failed"
[ "$(find walk -path '*seed-0002*' -name run.h5 | wc -l)" -eq 3 ] || fail "shard 1/2 did not run seed 2's whole chain"
[ "$(find walk -path '*seed-0001*' -name run.h5 | wc -l)" -eq 0 ] || fail "shard 1/2 ran a step of seed 1's chain"
# Bad shards: exit 2, one line naming --shard, nothing written.
for bad in 3/3 1/0 x/2 2 -1/3; do
  "$SIM" sweep spec.toml --out "bad" --shard "$bad" 2> err.txt
  [ $? -eq 2 ] || fail "--shard $bad was not refused with exit 2"
  grep -q -- "--shard" err.txt || fail "--shard $bad: the message does not name --shard: $(cat err.txt)"
  [ ! -e bad ] || fail "--shard $bad left a folder"
done
env -u SLURM_ARRAY_TASK_ID "$SIM" sweep spec.toml --out bad --shard auto 2> err.txt
[ $? -eq 2 ] && grep -q "SLURM_ARRAY_TASK_ID" err.txt || fail "--shard auto outside an array was not refused naming SLURM_ARRAY_TASK_ID"
echo "sweep shards: ok"
