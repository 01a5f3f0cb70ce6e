#!/usr/bin/env bash
# Issue #14: the phase label of short real runs whose state is unambiguous, in summary.json and from
# lfo-model phase; bad classifier thresholds exit 2 naming the threshold.
#  * The column at A = 1, S = 400 (the paper's Leidenfrost state with LFOs, T13 item 1): a dense
#    cluster floats ~18 d above a dilute hot layer (DI ≈ 18, phi_bot_max ≈ 0.05 ≪ 0.2).
#  * A bouncing bed: the column at A = 1, S = Γ = 2.5, a dense bed landing every cycle
#    (phi_bot_max ≈ 0.58 ≫ 0.4, no inversion).
. "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
SIM=$1
MODEL=$2
WORK=$3
SRC=$(cd "$(dirname "$0")/../.." && pwd)
fresh "$WORK"; cd "$WORK"
"$SIM" run --out leid --set run.periods=300 --set run.transient_periods=100 --quiet || fail "the Leidenfrost run failed"
"$SIM" run --out bed --set drive.strength=2.5 --set run.periods=60 --set run.transient_periods=20 --quiet || fail "the bed run failed"
grep -q '"phase": "leidenfrost"' leid/summary.json || fail "A = 1, S = 400 is not labelled leidenfrost: $(grep -A2 '"phase"' leid/summary.json)"
grep -q '"phase": "bouncing_bed"' bed/summary.json || fail "A = 1, S = 2.5 is not labelled bouncing_bed: $(grep -A2 '"phase"' bed/summary.json)"
grep -q '"phase_indicators"' bed/summary.json && grep -q '"rolls": 0' bed/summary.json || fail "summary.json lacks phase_indicators or rolls"
out=$("$MODEL" phase leid bed --csv) || fail "lfo-model phase failed"
echo "$out" | grep -q '^leid,.*,leidenfrost,' || fail "lfo-model phase does not label leid: $out"
echo "$out" | grep -q '^bed,.*,bouncing_bed,' || fail "lfo-model phase does not label bed: $out"
# The label follows the thresholds: with a Leidenfrost inversion demanded above the measured DI,
# the column is no longer Leidenfrost.
"$MODEL" phase leid --set leidenfrost_di=100 | grep -q "unclassified" || fail "the threshold leidenfrost_di did not act"
"$MODEL" phase leid --json | grep -q '"phase": "leidenfrost"' || fail "lfo-model phase --json"
# Bad thresholds: exit 2, one line naming the threshold and the allowed range or names.
for bad in "bed_phi_bot=2" "bed_phi_bot=nan" "convection_windows=1.5" "nosuch=1" "bed_phi_bot"; do
  "$MODEL" phase leid --set "$bad" >/dev/null 2>err.txt
  [ $? -eq 2 ] || fail "--set $bad: exit status not 2"
  [ "$(wc -l < err.txt)" -eq 1 ] || fail "--set $bad: not one line: $(cat err.txt)"
  grep -q "allowed" err.txt || fail "--set $bad: the message does not say what is allowed: $(cat err.txt)"
done
# The figure script labels the runs and draws the diagram, the fields and the snapshots.
"$SIM" run --out snap --set run.periods=40 --set run.transient_periods=10 --set output.snapshot_interval=20 --quiet || fail "the snapshot run failed"
/usr/bin/python3 "$SRC/data/studies/phase_figures.py" --lfo-model "$MODEL" --out figs leid bed snap 2>err.txt || fail "phase_figures.py failed: $(cat err.txt)"
for f in phase_diagram fields snapshots; do
  [ "$(head -c 8 "figs/$f.png" | od -An -tx1 | tr -d ' \n')" = "89504e470d0a1a0a" ] || fail "$f.png is missing or not a PNG"
done
grep -q '"bed": "bouncing_bed"' figs/phase_figures.json || fail "phase_figures.json does not name the runs' labels"
# A run without the observer: phase null in summary.json, and lfo-model phase refuses it (exit 2).
"$SIM" run --out nophase --set output.phase=false --set run.periods=20 --quiet || fail "the run without the observer failed"
grep -q '"phase": null' nophase/summary.json || fail "output.phase = false does not give phase null"
"$MODEL" phase nophase >/dev/null 2>&1; [ $? -eq 2 ] || fail "lfo-model phase accepted a run without the observer"
echo "phase: ok"
