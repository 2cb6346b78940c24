#!/usr/bin/env bash
# `make cluster-test`: the job array on a real SLURM scheduler. A throwaway one-node cluster
# (munged, slurmctld, slurmd, all as root, configuration and state under a temporary folder) runs
# experiments/slurm/sweep-array.sh as arrays of 3 tasks over the parameter study and over the
# canonical sweep. Each merged summary.json must be byte-identical to the committed, unsharded
# result. Then a task is cancelled mid-run with scancel and resubmitted alone: it resumes from its
# finished points and the merge is identical again. The daemons started here are stopped by
# their pids whatever happens; a failed task fails the test with the scheduler's own error text.
set -euo pipefail
cd "$(dirname "$0")/../.."
REPO=$PWD
START=$SECONDS
log() { echo "cluster-test: $*"; }
fail() {
    echo "cluster-test: FAILED: $*" >&2
    exit 1
}

[ "$(id -u)" = 0 ] || fail "run as root: it installs slurm-wlm and munge and starts their daemons"
if ! command -v slurmctld >/dev/null || ! command -v slurmd >/dev/null || ! command -v munged >/dev/null; then
    log "installing slurm-wlm and munge (Debian packages)"
    export DEBIAN_FRONTEND=noninteractive
    apt-get install -y -q slurm-wlm munge >/dev/null 2>&1 ||
        { apt-get update -q >/dev/null && apt-get install -y -q slurm-wlm munge >/dev/null; } ||
        fail "apt-get could not install slurm-wlm and munge"
fi
cargo build --release --locked --bin gait
GAIT=$REPO/target/release/gait

T=$(mktemp -d /tmp/gaitopt-slurm.XXXXXX)
chmod 700 "$T"
PIDS=()
stop_daemons() {
    local pid
    for pid in "${PIDS[@]}"; do
        kill "$pid" 2>/dev/null || true
    done
    for pid in "${PIDS[@]}"; do
        wait "$pid" 2>/dev/null || true
    done
    rm -rf "$T"
}
trap stop_daemons EXIT
# A signal ends the script through its exit trap too.
trap 'exit 130' INT TERM

# munge: a fresh key, its own socket; in the foreground so that its pid is ours.
dd if=/dev/urandom of="$T/munge.key" bs=1024 count=1 status=none
chmod 400 "$T/munge.key"
mkdir -m 700 "$T/munge"
munged --foreground --force --key-file="$T/munge.key" --socket="$T/munge/socket" \
    --pid-file="$T/munge/munged.pid" --log-file="$T/munge/munged.log" --seed-file="$T/munge/seed" \
    >"$T/munge/munged.out" 2>&1 &
PIDS+=($!)
for _ in $(seq 50); do [ -S "$T/munge/socket" ] && break; sleep 0.1; done
[ -S "$T/munge/socket" ] || fail "munged did not start: $(cat "$T/munge/munged.out" 2>/dev/null)"

HOST=$(hostname -s)
CPUS=$(nproc)
MEM_MB=$(($(awk '/MemTotal/ {print $2}' /proc/meminfo) / 1024 - 1024))
mkdir -p "$T/state" "$T/spool"
export SLURM_CONF=$T/slurm.conf
cat >"$SLURM_CONF" <<EOF
ClusterName=gaitopt-test
SlurmctldHost=$HOST(127.0.0.1)
SlurmctldPort=16817
SlurmdPort=16818
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
AuthInfo=socket=$T/munge/socket
CredType=cred/munge
StateSaveLocation=$T/state
SlurmdSpoolDir=$T/spool
SlurmctldPidFile=$T/slurmctld.pid
SlurmdPidFile=$T/slurmd.pid
SlurmctldLogFile=$T/slurmctld.log
SlurmdLogFile=$T/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
SchedulerType=sched/backfill
MpiDefault=none
ReturnToService=2
JobCompType=jobcomp/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
NodeName=$HOST NodeAddr=127.0.0.1 CPUs=$CPUS RealMemory=$MEM_MB State=UNKNOWN
PartitionName=test Nodes=$HOST Default=YES MaxTime=INFINITE State=UP
EOF
slurmctld -D -i -f "$SLURM_CONF" >"$T/slurmctld.out" 2>&1 &
PIDS+=($!)
slurmd -D -f "$SLURM_CONF" >"$T/slurmd.out" 2>&1 &
PIDS+=($!)
state=""
for _ in $(seq 100); do
    state=$(sinfo -h -n "$HOST" -o %T 2>/dev/null || true)
    [ "$state" = idle ] && break
    sleep 0.2
done
[ "$state" = idle ] || fail "the node is not idle ($state): $(tail -5 "$T/slurmctld.log" "$T/slurmd.log" 2>/dev/null)"
log "cluster up: node $HOST idle with $CPUS CPUs ($(sinfo -V))"

# Submits the array `tasks` (e.g. 1-3) of sweep-array.sh over `run` into `out`; waits for it
# unless the fourth argument is given (empty: do not wait). Prints the job id.
submit() {
    local run=$1 out=$2 tasks=$3 wait=${4---wait}
    sbatch --parsable $wait --array="$tasks" --chdir="$REPO" --output="$T/job-%A_%a.log" \
        --export=ALL,RUN="$run",OUT="$out",SHARDS=3 experiments/slurm/sweep-array.sh
}
report_failure() {
    local what=$1
    for f in "$T"/job-*.log; do [ -f "$f" ] && { echo "--- $f"; tail -20 "$f"; }; done >&2
    echo "--- slurmctld.log" >&2
    grep -iE "error|fail" "$T/slurmctld.log" | tail -10 >&2 || true
    fail "$what"
}
# Merges the shards of `out` and compares the merged summary with `committed`.
merge_and_compare() {
    local out=$1 committed=$2
    "$GAIT" merge "$out"/shard-* --out "$out/merged" >/dev/null || report_failure "gait merge of $out failed"
    log "merged $(ls -d "$out"/shard-* | wc -l) shards of $out"
    # The provenance's git block names the commit built, which differs from the one that made
    # the committed result; everything else must be the same bytes.
    cmp -s <(sed '/"git": {/,/}/d' "$out/merged/summary.json") <(sed '/"git": {/,/}/d' "$committed") \
        || fail "$out/merged/summary.json differs from $committed"
    log "identical: the merged summary.json is byte for byte $committed (but for the git commit)"
}

# 1. The parameter study as an array of 3 tasks.
job=$(submit experiments/parameter-study.json "$T/study" 1-3) || report_failure "the parameter study's array failed"
log "submitted and ran array job $job (3 tasks) over experiments/parameter-study.json"
merge_and_compare "$T/study" results/parameter-study/summary.json

# 2. The canonical sweep as an array of 3 tasks; task 2 is cancelled mid-run and resubmitted
# alone, resuming from the points it finished.
job=$(submit experiments/optimal-gait.json "$T/canonical" 1-3 "") || report_failure "sbatch refused the canonical array"
log "submitted array job $job (3 tasks) over experiments/optimal-gait.json"
# Task 2 is well under way once 40 of its 348 point files are written (the tasks take the
# node's CPUs one at a time, in order).
for _ in $(seq 1200); do
    [ "$(ls "$T/canonical/shard-2/points"/*/*.json 2>/dev/null | wc -l)" -ge 40 ] && break
    sleep 0.05
done
scancel "${job}_2" || fail "scancel ${job}_2 failed"
log "cancelled task ${job}_2 mid-run ($(ls "$T/canonical/shard-2/points"/*/*.json 2>/dev/null | wc -l) point files written)"
for _ in $(seq 3000); do
    [ -z "$(squeue -h -j "$job" -o %i 2>/dev/null)" ] && break
    sleep 0.2
done
[ -z "$(squeue -h -j "$job" -o %i 2>/dev/null)" ] || fail "array $job did not finish"
# The points task 2 finished before it was cancelled, with their modification times: the
# resubmitted task must take them as they are.
find "$T/canonical/shard-2/points" -name '*.json' -printf '%p %T@\n' | sort >"$T/kept-points"
[ ! -f "$T/canonical/shard-2/summary.json" ] || fail "task 2 finished before it could be cancelled"
for k in 1 3; do
    [ -f "$T/canonical/shard-$k/summary.json" ] || report_failure "task ${job}_$k wrote no summary"
done
again=$(submit experiments/optimal-gait.json "$T/canonical" 2) || report_failure "the resubmitted task 2 failed"
find "$T/canonical/shard-2/points" -name '*.json' -printf '%p %T@\n' | sort >"$T/points-after"
kept=$(wc -l <"$T/kept-points")
[ "$(comm -23 "$T/kept-points" "$T/points-after" | wc -l)" = 0 ] ||
    fail "the resubmitted task recomputed points its cancelled run had finished"
log "resubmitted task 2 alone as job $again: it kept the $kept points finished before the cancel and ran to the end"
merge_and_compare "$T/canonical" results/optimal-gait/summary.json

log "passed in $((SECONDS - START)) s"
