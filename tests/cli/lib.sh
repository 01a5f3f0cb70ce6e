# The CLI tests' shared preamble, sourced first by each: `. "$(dirname "${BASH_SOURCE[0]}")/lib.sh"`.
# Strict mode without -e (the tests read exit codes themselves; a test that wants -e adds it), a
# failure that prints its reason and exits 1, and a fresh work folder.
set -uo pipefail
fail() { echo "$*"; exit 1; }
# fresh DIR: DIR emptied (created if missing).
fresh() { rm -rf "$1" && mkdir -p "$1"; }
