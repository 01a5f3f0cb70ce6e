#!/bin/bash
# A sweep as a SLURM job array (docs/sweeps.md): each array task runs its share of the runs
# (lfo-sim sweep --shard auto reads SLURM_ARRAY_TASK_ID, _COUNT and _MIN), all into one folder.
#   sbatch --export=SPEC=data/studies/column-study.toml,OUT=runs/column-study data/slurm/sweep-array.sbatch
# Resubmitting the same array finishes what a time limit cut: finished runs are skipped, the
# others resume from their last checkpoint (run.checkpoint_interval, 100 T by default).
#SBATCH --job-name=lfo-sweep
#SBATCH --array=0-15
#SBATCH --cpus-per-task=4
#SBATCH --time=12:00:00
#SBATCH --signal=B:TERM@120
#SBATCH --output=lfo-sweep-%A_%a.log
set -euo pipefail
: "${SPEC:?set SPEC=the sweep spec}" "${OUT:?set OUT=the sweep folder}"
# SIGTERM (120 s before the limit, --signal above) makes every running run checkpoint and exit;
# exec hands it to lfo-sim directly.
exec lfo-sim sweep "$SPEC" --out "$OUT" --jobs "${SLURM_CPUS_PER_TASK:-1}" --shard auto --quiet
