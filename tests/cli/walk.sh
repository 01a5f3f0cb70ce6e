#!/usr/bin/env bash
# Issue #14: a sweep walk ([walk]) steps S up and down, each step starting from the previous
# step's final state. The walk equals a manual chain of `lfo-sim run --set init.kind=continue`
# bit for bit (every dataset of run.h5, and final_state.bin); killed mid-way (SIGKILL) and re-run it
# gives the same bits as an uninterrupted walk; a continuation that does not fit is refused
# (exit 2, no folder); bad walk specs exit 2 naming the entry.
. "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
SIM=$1
WORK=$2
PY=${PYTHON:-/usr/bin/python3}
fresh "$WORK"; cd "$WORK"
cat > walk.toml <<'SPEC'
seeds = [1, 2]
[set]
run.periods = 150.0
run.transient_periods = 10.0
run.checkpoint_interval = 20.0
[walk]
key = "drive.strength"
values = [300.0, 100.0, 200.0]
direction = "up-down"
SPEC
"$SIM" sweep walk.toml --out whole --jobs 2 --quiet || fail "the walk failed"
[ "$(find whole -name run.h5 | wc -l)" -eq 10 ] || fail "expected 10 runs (5 steps x 2 seeds)"
grep -q '"continues": "walk-002-up_strength-300.0"' whole/sweep.json || fail "the manifest does not say which step continues which"
grep -q 'continue_from = ".*/whole/walk-000-up_strength-100.0/seed-0002"' whole/walk-001-up_strength-200.0/seed-0002/config.toml ||
  fail "step 1 of seed 2 does not continue from step 0 of seed 2"

# The same walk by hand: step 0 from the lattice, then each step from the previous one.
S="--set run.periods=150.0 --set run.transient_periods=10.0 --set run.checkpoint_interval=20.0 --seed 2"
prev=""
k=0
for s in 100.0 200.0 300.0 200.0 100.0; do
  if [ -z "$prev" ]; then "$SIM" run --out m$k $S --set drive.strength=$s --quiet || fail "manual step $k failed"
  else "$SIM" run --out m$k $S --set drive.strength=$s --set init.kind=continue --set "init.continue_from=$PWD/$prev" --quiet || fail "manual step $k failed"; fi
  prev=m$k; k=$((k + 1))
done
steps=(walk-000-up_strength-100.0 walk-001-up_strength-200.0 walk-002-up_strength-300.0 walk-003-down_strength-200.0 walk-004-down_strength-100.0)
for k in 0 1 2 3 4; do
  cmp "m$k/final_state.bin" "whole/${steps[$k]}/seed-0002/final_state.bin" || fail "step $k: final state differs from the manual chain"
  "$PY" - "m$k/run.h5" "whole/${steps[$k]}/seed-0002/run.h5" <<'PYEOF' || fail "step $k: run.h5 differs from the manual chain"
import sys, h5py, numpy as np
def data(p):
    out = {}
    h5py.File(p).visititems(lambda n, o: out.__setitem__(n, o[()]) if isinstance(o, h5py.Dataset) else None)
    return out
a, b = data(sys.argv[1]), data(sys.argv[2])
bad = [k for k in a if k not in b or not np.array_equal(a[k], b[k], equal_nan=True)]
sys.exit(1 if bad or len(a) != len(b) else 0)
PYEOF
done
# The walk changes the state: the run at S = 200 on the way down differs from the way up.
cmp -s "whole/${steps[1]}/seed-0001/final_state.bin" "whole/${steps[3]}/seed-0001/final_state.bin" && fail "up and down steps are identical"

# Killed mid-way, then the same command again: the same final states as the uninterrupted walk.
"$SIM" sweep walk.toml --out killed --jobs 2 --quiet &
pid=$!
POLL=0.01 wait_until 10 found 3 killed summary.json
kill -9 "$pid"; wait "$pid" 2>/dev/null
[ "$(find killed -name summary.json | wc -l)" -lt 10 ] || fail "the walk finished before the kill; use longer runs"
"$SIM" sweep walk.toml --out killed --jobs 2 --quiet || fail "the re-run walk failed"
for k in 0 1 2 3 4; do for s in 0001 0002; do
  cmp "whole/${steps[$k]}/seed-$s/final_state.bin" "killed/${steps[$k]}/seed-$s/final_state.bin" || fail "step $k seed $s differs after kill and re-run"
done; done

# A continuation that does not fit (another N) or has no final state: exit 2, no folder.
"$SIM" run --out nofit --set box.lx=4 --set init.kind=continue --set "init.continue_from=$PWD/m0" --quiet 2>err.txt
[ $? -eq 2 ] && [ ! -e nofit ] && grep -q "init.continue_from" err.txt || fail "a continuation of another N was not refused cleanly"
"$SIM" run --out nofit --set init.kind=continue --set "init.continue_from=$PWD/nowhere" --quiet 2>err.txt
[ $? -eq 2 ] && [ ! -e nofit ] || fail "a continuation from a missing folder was not refused cleanly"
"$SIM" check --set init.kind=continue 2>err.txt; [ $? -eq 2 ] && grep -q "init.continue_from" err.txt || fail "continue without continue_from accepted"

# Bad walk specs: exit 2, the entry named, nothing written.
bad() {
  printf 'seeds = [1]\n[walk]\n%s\n' "$1" > bad.toml
  "$SIM" sweep bad.toml --out badout --quiet 2>err.txt
  [ $? -eq 2 ] && [ ! -e badout ] && grep -q "$2" err.txt || fail "bad walk '$1' not refused naming '$2': $(cat err.txt)"
}
bad 'key = "drive.strength"
values = [1.0]' "values"
bad 'key = "drive.strength"
values = [1.0, 2.0]
direction = "sideways"' "direction"
bad 'key = "drive.strengthh"
values = [1.0, 2.0]' "unknown config key"
bad 'values = [1.0, 2.0]' "key"
bad 'key = "box.lx"
values = [10.0, 20.0]' "cannot step the box"
bad 'key = "drive.strength"
values = [2.0, 2.0]' "twice"
# A walk into a folder whose path holds a quote, a backslash and a space (issue #23): each step's
# continuation is set as a value, written escaped, not pasted into --set text. Same bits as the
# plain folder's walk.
q='odd "dir" \ x'
mkdir -p "$q"
"$SIM" sweep walk.toml --out "$q/w" --jobs 2 --quiet || fail "a walk into a folder with a quote in its path failed"
cmp "$q/w/walk-004-down_strength-100.0/seed-0002/final_state.bin" whole/walk-004-down_strength-100.0/seed-0002/final_state.bin ||
  fail "the walk in the quoted folder differs from the plain one"
echo "walk: ok"
