#!/usr/bin/env bash
# Issue #24 item 5: a sweep on a real SLURM (Debian's slurmctld, slurmd, munge), started here as a
# throw-away single-node cluster: its own config folder, munged with its own key and socket, the
# daemons children of this shell, stopped by their PIDs at the end (and on any exit). Through the
# documented path (sbatch --array --export=ALL,SPEC=,OUT= data/slurm/sweep-array.sbatch) a sweep
# runs; one task is cancelled mid-run and the same array re-submitted; every run folder must equal
# the same sweep run locally, bit for bit. Then lfo-sim sweep --slurm submits the array and its
# gather job, whose fit.csv must equal lfo-model fit's. Exit 77 (skipped) only where the packages
# cannot be installed or the daemons cannot start here.
. "$(dirname "${BASH_SOURCE[0]}")/../cli/lib.sh"
SIM=$1
MODEL=$2
SRC=$3
WORK=$4
skip() { echo "SKIPPED: $*"; exit 77; }
pkgs=(slurmctld slurmd slurm-client munge)
missing=()
for p in "${pkgs[@]}"; do dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p"); done
if [ ${#missing[@]} -gt 0 ]; then
  [ "$(id -u)" -eq 0 ] || skip "needs ${missing[*]} (Debian) and root to install them"
  echo "installing ${missing[*]}"
  export DEBIAN_FRONTEND=noninteractive
  { apt-get install -y -qq --no-install-recommends "${missing[@]}" || { apt-get update -qq && apt-get install -y -qq --no-install-recommends "${missing[@]}"; }; } >/dev/null 2>&1 ||
    skip "cannot install ${missing[*]}"
fi
[ "$(id -u)" -eq 0 ] || skip "the throw-away cluster runs its daemons as root"
fresh "$WORK"; cd "$WORK"
mkdir -p etc state spool log munge && chmod 700 munge
head -c 1024 /dev/urandom > munge/munge.key && chmod 400 munge/munge.key
PIDS=()
queue_empty() { [ -z "$(squeue -h 2> /dev/null)" ]; }
no_process() { ! pgrep -x "$1"; }
gone() { ! kill -0 "$1" 2> /dev/null; }
node_idle() { sinfo -h -o %t 2> /dev/null | grep -q idle; }
cleanup() {
  # Jobs first (their processes are the daemons' children), then the daemons this test started.
  if [ -n "${SLURM_CONF:-}" ] && [ ${#PIDS[@]} -gt 1 ]; then
    scancel --quiet --user=root 2>/dev/null
    POLL=0.5 wait_until 30 queue_empty
  fi
  POLL=0.1 wait_until 5 no_process slurmstepd  # the job steps end before their slurmd
  for p in "${PIDS[@]}"; do kill -TERM "$p" 2>/dev/null; done
  for p in "${PIDS[@]}"; do POLL=0.1 wait_until 5 gone "$p"; kill -KILL "$p" 2>/dev/null; wait "$p" 2>/dev/null; done
}
trap cleanup EXIT
munged -F -f --socket="$WORK/munge/munge.socket" --key-file="$WORK/munge/munge.key" --log-file="$WORK/log/munged.log" \
  --pid-file="$WORK/munge/munged.pid" --seed-file="$WORK/munge/munged.seed" > log/munged.out 2>&1 &
PIDS+=($!)
POLL=0.1 wait_until 5 test -S munge/munge.socket
[ -S munge/munge.socket ] || skip "munged did not start: $(cat log/munged.out)"
H=$(hostname)
port=$((20000 + $$ % 20000))
cat > etc/slurm.conf <<CONF
ClusterName=lfotest
SlurmctldHost=$H
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$WORK/munge/munge.socket
SlurmctldPort=$port
SlurmdPort=$((port + 1))
StateSaveLocation=$WORK/state
SlurmdSpoolDir=$WORK/spool
SlurmctldPidFile=$WORK/slurmctld.pid
SlurmdPidFile=$WORK/slurmd.pid
SlurmctldLogFile=$WORK/log/slurmctld.log
SlurmdLogFile=$WORK/log/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
JobCompType=jobcomp/none
AccountingStorageType=accounting_storage/none
JobAcctGatherType=jobacct_gather/none
MpiDefault=none
ReturnToService=2
KillWait=10
MinJobAge=600
NodeName=$H CPUs=$(nproc) RealMemory=1000 State=UNKNOWN
PartitionName=debug Nodes=ALL Default=YES MaxTime=INFINITE State=UP
CONF
export SLURM_CONF=$WORK/etc/slurm.conf
slurmctld -D -i -f "$SLURM_CONF" > log/slurmctld.out 2>&1 &
PIDS+=($!)
sleep 1
slurmd -D -f "$SLURM_CONF" > log/slurmd.out 2>&1 &
PIDS+=($!)
POLL=0.5 wait_until 30 node_idle
sinfo -h -o %t 2>/dev/null | grep -q idle || skip "the single-node SLURM did not come up: $(tail -3 log/slurmctld.log log/slurmd.log 2>/dev/null)"
export PATH="$(dirname "$SIM"):$PATH"
wait_empty() { POLL=0.5 wait_until "${1:-120}" queue_empty || fail "jobs still queued: $(squeue)"; }

cat > spec.toml <<'SPEC'
seeds = "1-2"
[set]
run.periods = 3000.0
run.transient_periods = 10.0
run.checkpoint_interval = 500.0
[grid]
drive.strength = [144.0, 400.0]
SPEC
"$SIM" sweep spec.toml --out local --jobs 2 --quiet || fail "the local sweep failed"
# The documented command, as docs/sweeps.md gives it (here with 2 tasks and the logs in log/).
jid=$(sbatch --parsable --array=0-1 --export=ALL,SPEC=spec.toml,OUT=sw --output="$WORK/log/task-%A_%a.log" "$SRC/data/slurm/sweep-array.sbatch") ||
  fail "sbatch of the documented array failed"
# Cancel the array once both tasks have started a run (their logs say so), mid-run: every running
# run checkpoints, each task says it is resumable (and, cancelled, is not requeued).
both_started() { [ "$(cat log/task-"${jid}"_*.log 2> /dev/null | grep -c ": started")" -ge 2 ]; }
wait_until 15 both_started
sleep 0.5
scancel "$jid"
wait_empty
for t in 0 1; do
  grep -q ": interrupted: interrupted at t = " "log/task-${jid}_$t.log" || fail "cancelled task $t did not checkpoint its run: $(cat "log/task-${jid}_$t.log")"
  grep -q "lfo-sweep: resumable" "log/task-${jid}_$t.log" || fail "cancelled task $t did not say it is resumable: $(cat "log/task-${jid}_$t.log")"
done
[ "$(find sw -name summary.json | wc -l)" -lt 4 ] || fail "every run finished before the cancel: use longer runs"
# Re-submitting the same array finishes the sweep; no run is done twice.
jid2=$(sbatch --parsable --array=0-1 --export=ALL,SPEC=spec.toml,OUT=sw --output="$WORK/log/task-%A_%a.log" "$SRC/data/slurm/sweep-array.sbatch") ||
  fail "the re-submission failed"
wait_empty
cat log/task-"${jid2}"_*.log | grep -q ": resumed" || fail "the re-submitted array resumed nothing: $(cat log/task-"${jid2}"_*.log)"
for f in $(cd local && find . -name run.h5); do
  cmp "local/$f" "sw/$f" || fail "$f differs between SLURM (cancelled, re-submitted) and the local sweep"
  cmp "local/$(dirname "$f")/final_state.bin" "sw/$(dirname "$f")/final_state.bin" || fail "$(dirname "$f"): final state differs"
done
"$SIM" sweep --status sw --json | grep -q '"finished": 4' || fail "sweep --status does not count 4 finished: $("$SIM" sweep --status sw)"
# lfo-sim sweep --slurm: the array and the gather job (afterok), whose table is lfo-model fit's.
"$SIM" sweep spec.toml --out viaslurm --slurm --slurm-tasks 2 > submit.txt || fail "sweep --slurm failed: $(cat submit.txt)"
wait_empty
[ -f viaslurm/fit.csv ] || fail "the gather job wrote no fit.csv: $(cat viaslurm/slurm/*.log)"
"$MODEL" fit viaslurm --csv 2>/dev/null > fit-here.csv
cmp fit-here.csv viaslurm/fit.csv || fail "the gather job's table differs from lfo-model fit's"
for f in $(cd local && find . -name run.h5); do cmp "local/$f" "viaslurm/$f" || fail "viaslurm/$f differs from the local sweep"; done
echo "a sweep on a real SLURM: ok (cancel, re-submit and --slurm, bit for bit the local sweep)"
