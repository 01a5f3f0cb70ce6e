#!/bin/bash
# A sweep as a SLURM job array (docs/sweeps.md, "On a SLURM cluster"): every task claims the next
# unfinished, unlocked run of the sweep until none is left (lfo-sim sweep --shard dynamic), all
# into one folder, so any number of tasks share the work and re-submitted or extra tasks take
# what is left. Sizes fit any node: one CPU per task (raise --cpus-per-task and --jobs together).
#
#   sbatch --array=0-3 --export=ALL,SPEC=data/studies/column-study.toml,OUT=runs/column-study data/slurm/sweep-array.sbatch
#
# --export=ALL keeps PATH (lfo-sim must be on it, or set LFO_SIM=/path/to/lfo-sim). The task's
# log names every run it started, resumed, skipped and finished. 120 s before the time limit
# SLURM sends SIGUSR1 (--signal below), which this script hands on as SIGTERM: every running run
# writes a checkpoint and lfo-sim exits with 75, "interrupted"; the task then asks SLURM to
# requeue it (where the cluster allows it; LFO_REQUEUE=0 turns that off) or says to re-submit
# the same array. A task cancelled with scancel (SIGTERM) checkpoints the same way but is not
# requeued. Exit codes: 0 done, 75 interrupted (resumable), 1 a failure, 2 bad input.
#SBATCH --job-name=lfo-sweep
#SBATCH --array=0-3
#SBATCH --cpus-per-task=1
#SBATCH --time=12:00:00
#SBATCH --signal=B:USR1@120
#SBATCH --requeue
#SBATCH --open-mode=append
#SBATCH --output=lfo-sweep-%A_%a.log
set -uo pipefail
: "${SPEC:?set SPEC=the sweep spec (sbatch --export=ALL,SPEC=...,OUT=...)}" "${OUT:?set OUT=the sweep folder}"
SIM=${LFO_SIM:-lfo-sim}
command -v "$SIM" >/dev/null || { echo "lfo-sweep: $SIM is not on PATH (submit with --export=ALL, or set LFO_SIM)"; exit 2; }
echo "lfo-sweep: task ${SLURM_ARRAY_TASK_ID:-?} of job ${SLURM_ARRAY_JOB_ID:-${SLURM_JOB_ID:-?}} on $(hostname), $(date -u +%FT%TZ)"
# lfo-sim runs in the background so that this shell can hand it SIGTERM at once.
"$SIM" sweep "$SPEC" --out "$OUT" --jobs "${SLURM_CPUS_PER_TASK:-1}" --shard dynamic &
pid=$!
limit=0
trap 'limit=1; kill -TERM "$pid" 2>/dev/null' USR1   # the time limit is near
trap 'kill -TERM "$pid" 2>/dev/null' TERM INT        # scancel, or a signal by hand
wait "$pid"; rc=$?
# A trapped signal ends a wait early (status > 128): wait again for lfo-sim's own status.
while [ "$rc" -gt 128 ] && kill -0 "$pid" 2>/dev/null; do wait "$pid"; rc=$?; done
if [ "$rc" -gt 128 ]; then wait "$pid" 2>/dev/null; r=$?; [ "$r" -ne 127 ] && rc=$r; fi
echo "lfo-sweep: lfo-sim exited $rc, $(date -u +%FT%TZ)"
if [ "$rc" -eq 75 ]; then
  task="${SLURM_ARRAY_JOB_ID:-${SLURM_JOB_ID:-}}${SLURM_ARRAY_TASK_ID:+_$SLURM_ARRAY_TASK_ID}"
  if [ "$limit" = 1 ] && [ "${LFO_REQUEUE:-1}" = 1 ] && [ -n "$task" ] && scontrol requeue "$task" 2>/dev/null; then
    echo "lfo-sweep: resumable: interrupted with checkpoints; requeued $task"
  else
    echo "lfo-sweep: resumable: interrupted with checkpoints; re-submit the same array to continue"
  fi
fi
exit "$rc"
