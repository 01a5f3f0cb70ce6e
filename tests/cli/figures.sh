#!/usr/bin/env bash
# Issue #13: the paper-figure script on a small sweep writes every PNG (non-empty, a PNG) and
# figures.json naming the runs behind each; column_report.py writes its tables.
. "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
SIM=$1
MODEL=$2
SRC=$3
WORK=$4
fresh "$WORK"; cd "$WORK"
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
# The report's tables: one row per point, the CSV equal to lfo-model's, the JSON readable.
/usr/bin/python3 "$SRC/data/studies/column_report.py" --lfo-model "$MODEL" --out results sweep 2>err.txt || fail "column_report failed: $(cat err.txt)"
[ "$(grep -c '^| 1 | 5 | [0-9.]* | 2 | ' results/sweep.md)" = 2 ] || fail "sweep.md does not have one row per point: $(cat results/sweep.md)"
"$MODEL" fit sweep --csv 2>/dev/null | cmp -s - results/sweep.csv || fail "sweep.csv differs from lfo-model fit --csv"
/usr/bin/python3 -c "import json,sys; d=json.load(open('results/sweep.json')); sys.exit(0 if len(d['ensembles']) == 2 else 1)" ||
  fail "sweep.json does not hold the two points"
echo "figures: ok"
