#!/usr/bin/env bash
# Issue #12.9: an empty name given on purpose is refused with exit 2 and one line, never replaced by
# the default (the built-in column, CONFIG-run, one seed), and no folder is made.
. "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
SIM=$1
WORK=$2
fresh "$WORK"; cd "$WORK"
check() {  # needle command...
  local needle=$1; shift
  out=$("$@" 2>&1 >/dev/null); rc=$?
  [ "$rc" -eq 2 ] || { echo "exit $rc (expected 2): $*"; exit 1; }
  grep -qF -- "$needle" <<<"$out" || { echo "no '$needle' in: $out"; exit 1; }
  [ "$(wc -l <<<"$out")" -eq 1 ] || { echo "not one line: $out"; exit 1; }
}
check "the config file name is empty" "$SIM" check ""
check "the config file name is empty" "$SIM" run "" --out r
check "--out '': the folder name is empty" "$SIM" run --out "" --set run.periods=5
check "--seeds '': no seed given" "$SIM" run --out r --seeds ""
check "resume: the folder name is empty" "$SIM" resume ""
[ -z "$(ls -A)" ] || { echo "a refused command left files: $(ls -A)"; exit 1; }
echo "empty names: ok"
