#!/usr/bin/env bash
# Issue #13: lfo-sim sweep. A small grid runs; killed mid-way (SIGKILL) and re-run, it gives the
# same run folders bit for bit as an uninterrupted sweep; a changed spec is refused; bad specs
# exit 2 naming the key, before any run starts (no folder); lfo-model's table of the sweep equals
# the fits of the runs it is made of.
. "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
SIM=$1
MODEL=$2
WORK=$3
fresh "$WORK"; cd "$WORK"
cat > spec.toml <<'SPEC'
seeds = "1-2"
[set]
run.periods = 300.0
run.transient_periods = 10.0
run.checkpoint_interval = 20.0
[grid]
drive.strength = [144.0, 400.0]
[zip]
drive.amplitude = [0.4, 1.0]
particles.filling = [10.0, 12.0]
SPEC
"$SIM" sweep spec.toml --out whole --jobs 2 --quiet || fail "the sweep failed"
[ "$(find whole -name run.h5 | wc -l)" -eq 8 ] || fail "expected 8 runs (2 × 2 points × 2 seeds)"
grep -q '"runs_finished": 8' whole/sweep.json || fail "the manifest does not count 8 finished runs"
grep -q '"particles.filling": 10.0' whole/sweep.json || fail "the manifest lacks a point's keys"
# Killed mid-way, then the same command again: the same bits.
"$SIM" sweep spec.toml --out killed --jobs 2 --quiet &
pid=$!
POLL=0.02 wait_until 10 found 1 killed checkpoint.bin
sleep 0.3
kill -9 "$pid"; wait "$pid" 2>/dev/null
[ "$(find killed -name summary.json | wc -l)" -lt 8 ] || fail "the sweep finished before the kill; use longer runs"
"$SIM" sweep spec.toml --out killed --jobs 2 --quiet || fail "the re-run sweep failed"
for f in $(cd whole && find . -name run.h5); do cmp "whole/$f" "killed/$f" || fail "$f differs after kill and re-run"; done
[ -z "$(find killed -name checkpoint.bin)" ] || fail "checkpoints left behind"
# A changed spec against the folder: refused (exit 2), unless --force.
sed 's/run.periods = 300.0/run.periods = 310.0/' spec.toml > changed.toml

out=$("$SIM" sweep changed.toml --out whole 2>&1); rc=$?
[ "$rc" -eq 2 ] && grep -q "holds a sweep of another spec" <<<"$out" || fail "a changed spec: exit $rc: $out"
# Bad specs: exit 2 naming the key, no folder made.
bad() {  # needle, spec text
  printf '%s\n' "$2" > bad.toml
  out=$("$SIM" sweep bad.toml --out badout 2>&1); rc=$?
  [ "$rc" -eq 2 ] || fail "bad spec ($1): exit $rc: $out"
  grep -qF -- "$1" <<<"$out" || fail "bad spec: no '$1' in: $out"
  [ ! -e badout ] || fail "a bad spec left a folder"
}
bad "unknown config key 'drive.amplitde'" $'seeds = [1]\n[grid]\ndrive.amplitde = [1.0]'
bad "[grid] drive.strength: the list is empty" $'seeds = [1]\n[grid]\ndrive.strength = []'
bad "drive.strength = -4 is out of range" $'seeds = [1]\n[grid]\ndrive.strength = [100.0, -4.0]'
bad "init.seed cannot be swept" $'seeds = [1]\n[grid]\ninit.seed = [1, 2]'
bad "seeds: missing" $'[grid]\ndrive.strength = [100.0]'
bad "seed 3 is given twice" $'seeds = [3, 3]'
bad "[zip] particles.filling: 1 values where the other [zip] lists have 2" $'seeds = [1]\n[zip]\ndrive.amplitude = [0.4, 1.0]\nparticles.filling = [12.0]'
bad "unknown entry 'gird'" $'seeds = [1]\n[gird]\ndrive.strength = [100.0]'
# The sweep's table row of a point = the fit of that point's two runs given by hand.
"$MODEL" fit whole --csv --no-spectrum > table.csv 2>/dev/null || fail "lfo-model fit on the sweep folder failed"
[ "$(wc -l < table.csv)" -eq 5 ] || fail "expected a header and 4 rows: $(cat table.csv)"
point=strength-400.0_amplitude-1.0_filling-12.0
"$MODEL" fit "whole/$point/seed-0001" "whole/$point/seed-0002" --csv --no-spectrum > single.csv || fail "the single fit failed"
row=$(grep "^$point," table.csv | cut -d, -f5-)
[ "$row" = "$(sed -n 2p single.csv)" ] || fail "the sweep's row differs from its runs' fit: $row"
echo "sweep: ok"
