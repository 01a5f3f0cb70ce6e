#!/usr/bin/env bash
# Issue #13: the paper-figure script on a small sweep writes every PNG (non-empty, a PNG) and
# figures.json naming the runs behind each.
set -uo pipefail
SIM=$1
MODEL=$2
SRC=$3
WORK=$4
rm -rf "$WORK"; mkdir -p "$WORK"; cd "$WORK"
fail() { echo "$*"; exit 1; }
cat > spec.toml <<'SPEC'
seeds = [1, 2]
[set]
run.periods = 300.0
run.transient_periods = 20.0
drive.amplitude = 1.0
output.snapshot_interval = 10.0
[grid]
drive.strength = [144.0, 400.0]
SPEC
"$SIM" sweep spec.toml --out sweep --jobs 2 --quiet || fail "the sweep failed"
/usr/bin/python3 "$SRC/data/studies/paper_figures.py" --lfo-model "$MODEL" --out figs sweep 2>err.txt || fail "the script failed: $(cat err.txt)"
for f in fig1b_profiles fig3a_zcm fig3b_spectra fig4_lfo fig5_snapshots fig6_models; do
  [ -s "figs/$f.png" ] || fail "$f.png is missing or empty"
  [ "$(head -c 8 "figs/$f.png" | od -An -tx1 | tr -d ' \n')" = "89504e470d0a1a0a" ] || fail "$f.png is not a PNG"
done
grep -q '"fig3a_zcm.png"' figs/figures.json || fail "figures.json lacks the runs of fig3a"
echo "figures: ok"
