#!/usr/bin/env bash
# Issue #12.3: a full disk at the final write. On a small tmpfs the run exits 1 with one line (no
# HDF5 diagnostics, no crash), leaves no temporary file, and keeps the finished run in
# checkpoint.bin when that fits; `resume` then writes the outputs, bit for bit those of a run on
# a roomy disk. The end-of-run checkpoint is nearly as large as run.h5 (> 800 against 1200 KB), so
# on a disk too full for run.h5 it is the last periodic checkpoint that stands (write_file_atomic
# replaces a file only once its successor is complete) and resume re-simulates from there.
# Skipped (exit 77) where tmpfs cannot be mounted (not root, or a container).
. "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
SIM=$1
WORK=$2
umount "$WORK/small" 2>/dev/null; fresh "$WORK"; mkdir -p "$WORK/small"
args=(--quiet --set run.periods=600 --set run.checkpoint_interval=300)
if ! mount -t tmpfs -o size=1100k tmpfs "$WORK/small" 2>/dev/null; then
  echo "full-disk test skipped: cannot mount a tmpfs here (needs root outside a container)"; exit 77
fi
trap 'umount "$WORK/small" 2>/dev/null' EXIT
"$SIM" run --out "$WORK/roomy" "${args[@]}" || fail "the reference run failed"
# Checkpoints at 300 and 600 T (≈ 300 and 700 KB, format 9; both briefly during the second's write) fit in
# 1100 KiB; run.h5 (≈ 1200 KB) beside the second does not, nor does the end-of-run checkpoint (> 800 KB).
"$SIM" run --out "$WORK/small/r" "${args[@]}" 2>"$WORK/err"; rc=$?
[ "$rc" -eq 1 ] || fail "full disk: exit $rc, expected 1: $(cat "$WORK/err")"
[ "$(wc -l <"$WORK/err")" -eq 1 ] || fail "full disk: expected one line on stderr, got: $(cat "$WORK/err")"
grep -q "No space left on device" "$WORK/err" || fail "the message does not say why: $(cat "$WORK/err")"
grep -q "lfo-sim resume" "$WORK/err" || fail "the message does not say how to go on: $(cat "$WORK/err")"
ls -A "$WORK/small/r" | grep -q '\.tmp$' && fail "temporary files left: $(ls -A "$WORK/small/r")"
[ -f "$WORK/small/r/checkpoint.bin" ] || fail "no checkpoint kept"
for f in run.h5 summary.json profile_lab.csv; do [ ! -e "$WORK/small/r/$f" ] || fail "a partial output $f stands"; done
[ ! -f "$WORK/small/r/run.h5" ] || fail "a run.h5 stands on a full disk"
mount -o remount,size=8m "$WORK/small" || fail "cannot grow the tmpfs"
"$SIM" resume "$WORK/small/r" --quiet || fail "resume after freeing space failed"
cmp "$WORK/roomy/run.h5" "$WORK/small/r/run.h5" || fail "the resumed outputs differ from the roomy run's"
[ ! -f "$WORK/small/r/checkpoint.bin" ] || fail "the checkpoint stayed after the outputs were written"
# The issue's case: 300 KiB and no periodic checkpoint. Nothing fits: exit 1, one line that says
# the run is lost, no temporary file, no crash.
rm -rf "$WORK/small/r"
mount -o remount,size=300k "$WORK/small" || fail "cannot shrink the tmpfs"
"$SIM" run --out "$WORK/small/t" --quiet --set run.periods=600 --set run.checkpoint_interval=0 2>"$WORK/err"; rc=$?
[ "$rc" -eq 1 ] || fail "tiny disk: exit $rc"
[ "$(wc -l <"$WORK/err")" -eq 1 ] || fail "tiny disk: expected one line, got: $(cat "$WORK/err")"
grep -q "the run is lost" "$WORK/err" || fail "tiny disk: the message hides the loss: $(cat "$WORK/err")"
ls -A "$WORK/small/t" | grep -q '\.tmp$' && fail "tiny disk: temporary files left"
echo "full disk: ok"
