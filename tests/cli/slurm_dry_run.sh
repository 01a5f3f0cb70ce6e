#!/usr/bin/env bash
# lfo-sim sweep --slurm --dry-run (issue #24 item 4): writes DIR/slurm/array.sbatch — the template
# data/slurm/sweep-array.sbatch byte for byte but for the export line of SPEC, OUT and LFO_SIM
# after its #SBATCH lines — and gather.sbatch, prints the two sbatch commands (one CPU per task
# unless --jobs, the user's --sbatch options on both, the gather afterok the array) and submits
# nothing; bad --slurm-tasks is bad input.
. "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
SIM=$1
SRC=$2
WORK=$3
fresh "$WORK"; cd "$WORK"
cat > spec.toml <<'SPEC'
seeds = "1-3"
[set]
run.periods = 10.0
[grid]
drive.strength = [144.0, 400.0]
SPEC
PATH=/nonexistent "$SIM" sweep spec.toml --out "it's here" --slurm --dry-run --sbatch "--time=0:10:00 --partition=short" > out.txt ||
  fail "--slurm --dry-run failed: $(cat out.txt)"
a="it's here/slurm/array.sbatch"
[ -x "$a" ] && [ -x "it's here/slurm/gather.sbatch" ] || fail "the scripts are not written (or not executable)"
grep -v -e '^# Filled in by lfo-sim sweep --slurm:$' -e '^export SPEC=' "$a" | cmp - "$SRC/data/slurm/sweep-array.sbatch" ||
  fail "array.sbatch is not the template plus its exports: $(diff <(grep -v '^export SPEC=' "$a") "$SRC/data/slurm/sweep-array.sbatch")"
grep -q "^export SPEC='$WORK/spec.toml' OUT='$WORK/it'\\\\''s here' LFO_SIM='.*lfo-sim'$" "$a" || fail "the exports are wrong: $(grep '^export' "$a")"
# The exports come after the last #SBATCH line (sbatch reads no directive after a command).
last=$(grep -n '^#SBATCH' "$a" | tail -1 | cut -d: -f1); ex=$(grep -n '^export SPEC=' "$a" | cut -d: -f1)
[ "$ex" -gt "$last" ] || fail "the exports stand before an #SBATCH line"
grep -q "^sbatch --parsable --array=0-5 --cpus-per-task=1 .*--time=0:10:00 --partition=short .*array.sbatch'\?$" out.txt || fail "the array command: $(cat out.txt)"
grep -q "^sbatch --parsable --dependency=afterok:AFTEROK_JOBID .*--time=0:10:00 --partition=short .*gather.sbatch" out.txt || fail "the gather command: $(cat out.txt)"
bash -n "$a" && bash -n "it's here/slurm/gather.sbatch" || fail "a script does not parse"
grep -q "fit \"\$OUT\" --csv" "it's here/slurm/gather.sbatch" || fail "the gather job does not fit the sweep"
[ ! -e "it's here/sweep.json" ] || fail "--dry-run started the sweep"
"$SIM" sweep spec.toml --out d --slurm --dry-run --jobs 4 --slurm-tasks 2 | grep -q -- "--array=0-1 --cpus-per-task=4" || fail "--jobs and --slurm-tasks are not the task's size and count"
"$SIM" sweep spec.toml --out d --slurm --dry-run --slurm-tasks 0 2>/dev/null; rc=$?
[ "$rc" -eq 2 ] || fail "--slurm-tasks 0: exit $rc, not 2"
echo "sweep --slurm --dry-run: ok"
