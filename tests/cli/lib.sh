# The CLI tests' shared preamble, sourced first by each: `. "$(dirname "${BASH_SOURCE[0]}")/lib.sh"`.
# Strict mode without -e (the tests read exit codes themselves; a test that wants -e adds it), a
# failure that prints its reason and exits 1, and a fresh work folder.
set -uo pipefail
fail() { echo "$*"; exit 1; }
# fresh DIR: DIR emptied (created if missing).
fresh() { rm -rf "$1" && mkdir -p "$1"; }
# wait_until SECONDS COMMAND...: runs COMMAND (output discarded) every POLL seconds (default 0.05;
# POLL=0.01 for a tight race) until it succeeds, or fails once SECONDS have passed. The limits are
# generous: they cost time only when something is already wrong, and a sanitized build starts slowly.
wait_until() {
  local limit=$1 poll=${POLL:-0.05}
  shift
  local end=$(($(date +%s%N) + limit * 1000000000))
  until "$@" > /dev/null 2>&1; do
    [ "$(date +%s%N)" -lt "$end" ] || return 1
    sleep "$poll"
  done
}
# found N DIR NAME: DIR holds at least N files called NAME (at any depth).
found() { [ "$(find "$2" -name "$3" 2> /dev/null | wc -l)" -ge "$1" ]; }
