#!/usr/bin/env bash
# Issue #14 (label validation): lfo's classifier on real runs of the states it was tuned on
# (docs/phase.md), long enough for each state to form, and the convective state's rolls.
#  * A = 1, l_x = 40, S = 400, 300 T after 200 T: convection with two rolls (R = 2) in every
#    100 T window (the fields show dense plumes descending at both walls; K_mf ≈ 0.04 ≫ 0.01).
#  * the same box, 100 T after 200 T (one phase window): convection, judged on its one window, the
#    rule saying that the persistence was not tested (issue #21 item 5).
#  * A = 4, l_x = 20, S = 12 (Γ = 3), 100 T after 50 T: a bouncing bed (φ_bot^max ≈ 0.59 ≫ 0.5).
#  * A = 4, l_x = 20, S = 100, 100 T after 50 T: Leidenfrost (DI ≈ 3.7, φ_bot^max ≈ 0.35 < 0.5,
#    K_mf ≈ 10⁻⁴ ≪ 0.01).
# Each label is far from its thresholds (the margins above), so a change that moves a label is a
# change in the physics or the indicators, not noise.
set -uo pipefail
SIM=$1
MODEL=$2
WORK=$3
rm -rf "$WORK"; mkdir -p "$WORK"; cd "$WORK"
fail() { echo "$*"; exit 1; }
"$SIM" run --out conv --set box.lx=40 --set run.periods=300 --set run.transient_periods=200 --quiet || fail "convection run failed"
"$SIM" run --out conv_short --set box.lx=40 --set run.periods=100 --set run.transient_periods=200 --quiet || fail "short convection run failed"
"$SIM" run --out bed --set drive.amplitude=4 --set drive.strength=12 --set box.lx=20 --set run.periods=100 --set run.transient_periods=50 --quiet || fail "bed run failed"
"$SIM" run --out leid --set drive.amplitude=4 --set drive.strength=100 --set box.lx=20 --set run.periods=100 --set run.transient_periods=50 --quiet || fail "Leidenfrost run failed"
out=$("$MODEL" phase conv conv_short bed leid --csv) || fail "lfo-model phase failed"
echo "$out"
echo "$out" | grep -q '^conv,.*,convection,' || fail "A = 1, l_x = 40, S = 400 is not convection"
grep -q '"rolls": 2' conv/summary.json || fail "the convection does not have R = 2"
grep -q '"window_rolls": \[' conv/summary.json && [ "$(tr -d ' \n' < conv/summary.json | grep -o '"window_rolls":\[[0-9,]*\]')" = '"window_rolls":[2,2,2]' ] ||
  fail "R = 2 is not in every window: $(tr -d ' \n' < conv/summary.json | grep -o '"window_rolls":\[[0-9,]*\]')"
echo "$out" | grep -q '^conv_short,.*,convection,' || fail "a 100 T run of the convecting box is not convection"
grep -q 'persistence not tested' conv_short/summary.json || fail "the short run's phase_rule does not say that persistence was not tested"
echo "$out" | grep -q '^bed,.*,bouncing_bed,' || fail "A = 4, S = 12 is not a bouncing bed"
echo "$out" | grep -q '^leid,.*,leidenfrost,' || fail "A = 4, S = 100 is not Leidenfrost"
echo "phase states: ok"
