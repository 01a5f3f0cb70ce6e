#!/usr/bin/env bash
# Issue #25 item 9: the engine, the run library and the tools under AddressSanitizer and
# UndefinedBehaviorSanitizer (LFO_SANITIZE=ON: every report aborts, -fno-sanitize-recover). A
# tree of its own is configured and built (the targets below only: ≈ 5 min on 2 cores), then
#   * the unit suites that restore, forge and fuzz state and drive the engine (checkpoints,
#     forged checkpoints and continued states, run-file and config fuzzing, the engine, librun);
#   * the CLI scripts through the sanitized binaries: a run killed and resumed bit for bit
#     (kill_resume.sh), a sweep with a walk (walk.sh), every hostile input (hostile.sh);
#   * a riding run, and a column run fitted by lfo-model.
# Leak checking is off: a killed or interrupted process holds its memory by design, and the
# tests read exit codes (LeakSanitizer would change them). Usage: asan.sh SRC WORK
. "$(dirname "${BASH_SOURCE[0]}")/../cli/lib.sh"
SRC=$1
WORK=$2
B="$WORK/build"
mkdir -p "$WORK"
cmake -S "$SRC" -B "$B" -DLFO_SANITIZE=ON -DLFO_BUILD_PYTHON=OFF -DLFO_BUILD_BENCH=OFF -DLFO_IPO=OFF -DLFO_WERROR=OFF \
  -DCMAKE_BUILD_TYPE=RelWithDebInfo > "$WORK/configure.log" 2>&1 || fail "configure failed: $(tail -5 "$WORK/configure.log")"
SUITES="test_sim_observe test_sim_forged_state test_sim_run_file_fuzz test_fuzz test_sim_config test_sim_engine test_run"
cmake --build "$B" -j2 --target lfo-sim lfo-model $SUITES > "$WORK/build.log" 2>&1 || fail "build failed: $(grep -m5 error "$WORK/build.log")"
export ASAN_OPTIONS=detect_leaks=0:abort_on_error=0:halt_on_error=1:exitcode=99
export UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1:exitcode=99
for t in $SUITES; do
  "$B/tests/$t" --gtest_brief=1 > "$WORK/$t.log" 2>&1 || fail "$t under ASan+UBSan: $(grep -m3 -E 'ERROR|runtime error|FAILED' "$WORK/$t.log")"
done
SIM="$B/tools/lfo-sim"
MODEL="$B/tools/lfo-model"
bash "$SRC/tests/cli/kill_resume.sh" "$SIM" "$WORK/kill_resume" > "$WORK/kill_resume.log" 2>&1 || fail "kill_resume.sh: $(tail -3 "$WORK/kill_resume.log")"
bash "$SRC/tests/cli/walk.sh" "$SIM" "$WORK/walk" > "$WORK/walk.log" 2>&1 || fail "walk.sh: $(tail -3 "$WORK/walk.log")"
bash "$SRC/tests/cli/hostile.sh" "$SIM" "$MODEL" "$SRC" "$WORK/hostile" > "$WORK/hostile.log" 2>&1 || fail "hostile.sh: $(tail -3 "$WORK/hostile.log")"
cd "$WORK"
"$SIM" run --set engine.riding=true --set drive.gamma=1.5 --set run.periods=20 --set run.transient_periods=5 --out riding --quiet --force \
  2> riding.log || fail "a riding run: $(tail -3 riding.log)"
"$SIM" run --set run.periods=300 --set run.transient_periods=20 --out column --quiet --force 2> column.log || fail "a column run: $(tail -3 column.log)"
"$MODEL" fit column > fit.log 2>&1 || fail "lfo-model fit: $(tail -3 fit.log)"
# A report from a process whose exit code a script does not read (one it killed) is found here.
if grep -rl -E "ERROR: AddressSanitizer|SUMMARY: UndefinedBehaviorSanitizer" "$WORK" --exclude-dir=build > reports.txt 2>/dev/null; then
  fail "sanitizer reports in: $(head -3 reports.txt | tr '\n' ' ')"
fi
echo "ASan+UBSan: ok"
