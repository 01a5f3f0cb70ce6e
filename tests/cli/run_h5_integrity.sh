#!/usr/bin/env bash
# Issue #12.7: run.h5's datasets carry HDF5's Fletcher-32 checksum, so a run file corrupted on
# disk is refused by lfo-model (exit 2, one line naming the file) instead of giving wrong numbers.
. "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
SIM=$1
MODEL=$2
WORK=$3
fresh "$WORK"
"$SIM" run --out "$WORK/ok" --quiet --set run.periods=300 --set run.transient_periods=20 || exit 1
"$MODEL" fit "$WORK/ok" --no-spectrum --json >/dev/null || { echo "the intact run does not fit"; exit 1; }
cp -r "$WORK/ok" "$WORK/bad"
# 64 bytes in the middle of /series/z_cm's data (its chunk's offset from h5py: Debian's
# python3-h5py, installed by .ci/install-deps.sh).
offset=$(/usr/bin/python3 -c "import h5py; c = h5py.File('$WORK/bad/run.h5')['/series/z_cm'].id.get_chunk_info(0); print(c.byte_offset + c.size // 2)") ||
  { echo "cannot locate z_cm's chunk"; exit 1; }
printf '%064d' 0 | dd of="$WORK/bad/run.h5" bs=1 seek="$offset" conv=notrunc status=none
out=$("$MODEL" fit "$WORK/bad" --no-spectrum 2>&1 >/dev/null); rc=$?
[ "$rc" -eq 2 ] || { echo "a corrupted run.h5 gave exit $rc: $out"; exit 1; }
grep -q "run.h5" <<<"$out" || { echo "the message does not name the file: $out"; exit 1; }
[ "$(wc -l <<<"$out")" -eq 1 ] || { echo "not one line: $out"; exit 1; }
echo "run.h5 integrity: ok ($out)"
