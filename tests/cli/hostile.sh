#!/usr/bin/env bash
# Issue #25 (first part): hostile inputs that crashed, hung or were silently accepted now exit 2
# with one line naming the key, and leave nothing behind: a lattice of spacing 1e10 (it crashed in
# the engine), a snapshot every 1e-300 T and a box of 2^31 d (they hung ignoring SIGTERM), a
# checkpoint every 1e-12 T, a FIFO, a folder or /proc/self/mem as CONFIG, two members of one
# exclusive group as overrides (the later one won), --shard '' (it ran everything),
# --window-fraction nan (it passed the range check), a damaged sweep.json or one whose run folder
# is not a string (raw JSON exception, exit 1); and what mixed or was left behind: two specs
# started into one folder at once, a dead writer's temporary file after a resume, a walk step that
# lost its final state. Second part: check refuses what run refuses (a continued run's missing
# source, t_c ~ T, e_n and q that end in a Zeno loop), values and paths with a line break stay on
# one line, lfo-model refuses a series no run can have recorded, an appended checkpoint is called
# so, and shards of two counts in one folder at once warn.
. "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
SIM=$1
MODEL=$2
SRC=$3
WORK=$4
fresh "$WORK"; cd "$WORK"
# expect2 NEEDLE CMD...: exit 2, one line on stderr holding NEEDLE, within 10 s, no folder X left.
expect2() {
  local needle=$1; shift
  local out rc
  out=$(timeout 10 "$@" 2>&1 >/dev/null); rc=$?
  [ "$rc" -eq 2 ] || fail "exit $rc (expected 2): $*: $out"
  [ "$(wc -l <<<"$out")" -eq 1 ] || fail "not one line: $*: $out"
  grep -qF -- "$needle" <<<"$out" || fail "'$needle' not in: $out ($*)"
  [ ! -e X ] || fail "a folder was left behind: $*"
}
expect2 "init.spacing = 1e+10 puts the initial lattice's top" "$SIM" run --set box.lx=3.0 --set box.ly=3.0 --set particles.n=20 --set init.spacing=1e10 --set run.periods=5 --out X
expect2 "output.snapshot_interval = 1e-300 is out of range" "$SIM" run --set output.snapshot_interval=1e-300 --set run.periods=5 --out X
expect2 "run.checkpoint_interval = 1e-12 is out of range" "$SIM" run --set run.checkpoint_interval=1e-12 --set run.periods=5 --out X
expect2 "engine.neighbour_shell = 1e-12 is out of range" "$SIM" run --set engine.neighbour_shell=1e-12 --set run.periods=5 --out X
expect2 "cells of" "$SIM" run --set particles.n=300 --set box.ly=2147483648 --set run.periods=5 --out X
mkfifo fifo.toml
expect2 "not a config file (not a regular file)" "$SIM" run fifo.toml --out X
mkdir folder.toml
expect2 "not a config file (a folder)" "$SIM" check folder.toml
expect2 "not a config file" "$SIM" check /proc/self/mem
expect2 "drive.amplitude: the run needs" "$SIM" check --set drive.amplitude=9007199254740993   # > 2^53: it was exit 1, "bad optional access"
expect2 "drive.gamma and drive.omega are both set" "$SIM" run --set drive.gamma=25 --set drive.omega=5 --out X
cat > spec.toml <<'SPEC'
seeds = [1]
[set]
run.periods = 20.0
drive.gamma = 25.0
[walk]
key = "drive.strength"
values = [100.0, 200.0]
SPEC
expect2 "drive.gamma and drive.strength are both set" "$SIM" sweep spec.toml --out X
expect2 "--shard '': allowed I/N" "$SIM" sweep spec.toml --out X --shard ''
expect2 "--window-fraction: allowed a finite number in [0.01, 0.99], got 'nan'" "$MODEL" fit nothing --window-fraction nan
# sweep.json damaged, or with a run folder that is not a string: one line, exit 2, nothing run.
cat > ok.toml <<'SPEC'
seeds = [1]
[set]
run.periods = 20.0
run.transient_periods = 5.0
[grid]
drive.strength = [100.0]
SPEC
"$SIM" sweep ok.toml --out sw --quiet || fail "the small sweep failed"
cp sw/sweep.json good.json
printf '{"points": [' > sw/sweep.json
expect2 "not an lfo sweep manifest (damaged?)" "$SIM" sweep ok.toml --out sw
/usr/bin/python3 -c "
import json; m = json.load(open('good.json')); m['points'][0]['runs'][0]['dir'] = 5; json.dump(m, open('sw/sweep.json', 'w'))"
expect2 "not an lfo sweep manifest (a run without its folder)" "$MODEL" fit sw
expect2 "not an lfo sweep manifest (a run without its folder)" "$SIM" sweep --status sw
/usr/bin/python3 -c "
import json; m = json.load(open('good.json')); m['points'][0]['runs'][0]['dir'] = '../../etc'; json.dump(m, open('sw/sweep.json', 'w'))"
expect2 "a run folder outside the sweep" "$MODEL" fit sw
# Two specs sharded into one folder at once: one claims it, the other is refused (they mixed).
sed 's/100.0/200.0/' ok.toml > other.toml
"$SIM" sweep ok.toml --out mix --shard 0/2 --quiet 2> mixa.txt & a=$!
"$SIM" sweep other.toml --out mix --shard 1/2 --quiet 2> mixb.txt & b=$!
wait "$a"; ra=$?; wait "$b"; rb=$?
[ "$((ra + rb))" -eq 2 ] && { [ "$ra" -eq 2 ] || [ "$rb" -eq 2 ]; } || fail "two specs into one folder: exits $ra and $rb (one 0, one 2): $(cat mixa.txt mixb.txt)"
cat mixa.txt mixb.txt | grep -q "holds a sweep of another spec" || fail "the refused one does not say why: $(cat mixa.txt mixb.txt)"
# A dead writer's temporary file is gone after a successful resume.
"$SIM" run --out tmpf --set run.periods=20000 --set run.transient_periods=5 --quiet & p=$!
wait_until 10 test -f tmpf/checkpoint.bin
sleep 0.3; kill -KILL "$p"; wait "$p" 2>/dev/null
[ -f tmpf/checkpoint.bin ] || "$SIM" run --out tmpf --set run.periods=20000 --set run.transient_periods=5 --set run.checkpoint_interval=0 --quiet --force 2>/dev/null
printf 'partial' > tmpf/.run.h5.99999.tmp
timeout 60 "$SIM" resume tmpf --quiet 2>/dev/null & p=$!
sleep 0.5; kill -TERM "$p"; wait "$p"
[ ! -e tmpf/.run.h5.99999.tmp ] || fail "a dead writer's temporary file survived the resume"
# A walk whose finished middle step lost its final state: the sweep re-runs that step (it counted
# as finished, and the next step failed with exit 2 leaving a folder behind).
cat > walk.toml <<'SPEC'
seeds = [1]
[set]
run.periods = 20.0
run.transient_periods = 5.0
[walk]
key = "drive.strength"
values = [100.0, 200.0, 300.0]
direction = "up"
SPEC
"$SIM" sweep walk.toml --out w --quiet || fail "the walk failed"
cp w/walk-002-up_strength-300.0/seed-0001/final_state.bin last.bin
rm w/walk-001-up_strength-200.0/seed-0001/final_state.bin
"$SIM" sweep walk.toml --out w --quiet || fail "the walk with a lost final state did not run again"
[ -f w/walk-001-up_strength-200.0/seed-0001/final_state.bin ] || fail "the step that lost its final state was not redone"
cmp last.bin w/walk-002-up_strength-300.0/seed-0001/final_state.bin || fail "the redone walk differs from the first"
# Check refuses what run refuses (issue #25 item 7): a continued run's missing source, a TC
# window as long as a period, e_n and q that end in a Zeno loop.
mkdir -p nosource
expect2 "final_state.bin: missing" "$SIM" check --set init.kind=continue --set init.continue_from='"nosource"'
expect2 "collision.tc = 1000000: allowed 0 ≤ t_c ≤ 0.01 min(T, t_g)" "$SIM" check --set collision.tc=1e6
expect2 "collision.normal_restitution = 5e-324 is out of range: allowed [0.001, 1]" "$SIM" check --set collision.normal_restitution=5e-324
expect2 "particles.inertia_factor = 1e-100 is out of range" "$SIM" check --set particles.inertia_factor=1e-100
# Values and paths holding a line break are quoted on one line (item 8: two-line errors).
expect2 'got "bi\nparabolic"' "$SIM" check --set 'drive.shape="bi\nparabolic"'
mkdir -p "$(printf 'two\nlines')"
expect2 "'two\nlines' is not a run folder" "$SIM" resume "$(printf 'two\nlines')"
# A run file whose series no run can have recorded is refused by lfo-model, not fitted (item 3:
# n_below = -1 gave rho_g 0.051 for 0.146 without a word).
cp -r sw/strength-100.0/seed-0001 forged
/usr/bin/python3 -c "
import h5py; f = h5py.File('forged/run.h5', 'r+'); f['series/n_below'][3] = -1; f.close()"
expect2 "/series/n_below[3] is not a count within 0 … n" "$MODEL" fit forged
# A checkpoint with bytes appended is called so, not "truncated" (item 8).
"$SIM" run --out app --set run.periods=20000 --set run.transient_periods=5 --quiet & p=$!
wait_until 10 test -f app/checkpoint.bin
kill -TERM "$p"; wait "$p"
printf 'extra' >> app/checkpoint.bin
expect2 "5 bytes after the checkpoint's payload" "$SIM" resume app
# The same spec sharded with two counts at once: the later shard warns (item 5).
cat > long.toml <<'SPEC'
seeds = [1, 2, 3]
[set]
run.periods = 20000.0
run.transient_periods = 5.0
[grid]
drive.strength = [100.0]
SPEC
"$SIM" sweep long.toml --out two --shard 0/2 --quiet 2> two_a.txt & a=$!
wait_until 10 compgen -G 'two/.lfo-shard.*'
"$SIM" sweep long.toml --out two --shard 0/3 --quiet 2> two_b.txt & b=$!
wait_until 30 test -s two_b.txt
kill -TERM "$a" "$b"; wait "$a"; wait "$b"
grep -q "warning: shard 0/3 runs beside shard 0/2" two_b.txt || fail "shards of two counts at once: no warning: $(cat two_b.txt)"
! grep -q warning two_a.txt || fail "the first shard warned: $(cat two_a.txt)"
ls two/.lfo-shard.* >/dev/null 2>&1 && fail "a shard's mark survived its process: $(ls -a two)"
echo "hostile inputs: ok"
