#!/usr/bin/env bash
# A real single-node Slurm (Debian's slurm-wlm and munge, its own configuration and munge key in a
# temporary folder, slurmctld + slurmd on this machine with 2 CPUs): a sweep of 8 trials submitted
# as 4 array tasks with `clearbag sim sweep --slurm`, one task cancelled mid-run and resubmitted
# with --resubmit-failed, the merge job awaited; the merged records and summary.json must equal
# those of the same sweep run here with --jobs 1. Stops the daemons it started by their pids.
# Exits 77 (CTest SKIP_RETURN_CODE), saying why, where Slurm cannot be started.
#   tests/cluster/slurm_cluster_test.sh CLEARBAG_BINARY [KEEP_DIR]
# KEEP_DIR: keep the folder there and print the transcript lines (docs/cluster.md was made so).
set -uo pipefail
cli=$(readlink -f "$1")
keep=${2:-}
here=$(cd "$(dirname "$0")" && pwd)
skip() { echo "SKIP: $*"; exit 77; }
fail() { echo "FAIL: $*"; exit 1; }
say() { echo "+ $*"; }

for b in munged slurmctld slurmd sbatch squeue scancel scontrol sinfo python3; do
  command -v "$b" >/dev/null || skip "$b is not installed (scripts/setup.sh installs slurm-wlm and munge)"
done
[[ $(id -u) -eq 0 ]] || skip "slurmd must run as root here (SlurmdUser=root)"
"$cli" sim --help >/dev/null 2>&1 || skip "clearbag is built without the simulator"

if [[ -n "$keep" ]]; then t=$keep; rm -rf "$t"; mkdir -p "$t"; else t=$(mktemp -d /tmp/clearbag_slurm.XXXXXX); fi
chmod 755 "$t"
pids=()
cleanup() {
  for f in "$t/slurmd.pid" "$t/slurmctld.pid" "$t/munge/munged.pid"; do
    [[ -s "$f" ]] && kill "$(cat "$f")" 2>/dev/null
  done
  sleep 1
  for f in "$t/slurmd.pid" "$t/slurmctld.pid" "$t/munge/munged.pid"; do
    [[ -s "$f" ]] && kill -9 "$(cat "$f")" 2>/dev/null
  done
  [[ -z "$keep" ]] && rm -rf "$t"
}
trap cleanup EXIT

# munge: its own key and socket.
mkdir -m 700 "$t/munge"
dd if=/dev/urandom of="$t/munge/munge.key" bs=1024 count=1 status=none
chmod 400 "$t/munge/munge.key"
munged --key-file="$t/munge/munge.key" --socket="$t/munge/munge.socket" --pid-file="$t/munge/munged.pid" \
  --log-file="$t/munge/munged.log" --seed-file="$t/munge/munged.seed" --force ||
  skip "munged does not start: $(tail -3 "$t/munge/munged.log" 2>/dev/null)"

free_port() { python3 -c 'import socket; s=socket.socket(); s.bind(("127.0.0.1",0)); print(s.getsockname()[1])'; }
host=$(hostname -s)
mkdir -p "$t/state" "$t/spool"
cat > "$t/slurm.conf" <<CONF
ClusterName=clearbagtest
SlurmctldHost=$host
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$t/munge/munge.socket
SlurmUser=root
SlurmdUser=root
SlurmctldPort=$(free_port)
SlurmdPort=$(free_port)
StateSaveLocation=$t/state
SlurmdSpoolDir=$t/spool
SlurmctldPidFile=$t/slurmctld.pid
SlurmdPidFile=$t/slurmd.pid
SlurmctldLogFile=$t/slurmctld.log
SlurmdLogFile=$t/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
MpiDefault=none
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
ReturnToService=2
MinJobAge=600
SchedulerParameters=sched_interval=2
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
NodeName=$host CPUs=2 State=UNKNOWN
PartitionName=debug Nodes=$host Default=YES MaxTime=INFINITE State=UP
CONF
export SLURM_CONF=$t/slurm.conf
slurmctld -f "$SLURM_CONF" || skip "slurmctld does not start: $(tail -3 "$t/slurmctld.log" 2>/dev/null)"
slurmd -f "$SLURM_CONF" || skip "slurmd does not start: $(tail -3 "$t/slurmd.log" 2>/dev/null)"
for _ in $(seq 60); do
  sinfo -h -o %t 2>/dev/null | grep -qx idle && break
  sleep 1
done
sinfo -h -o %t 2>/dev/null | grep -qx idle || skip "the node is not idle after 60 s: $(sinfo 2>&1 | tail -2)"

# A coarse film (5x5 particles a layer, ~4 s of CPU a trial): the test checks the records, not the physics.
matrix=(--planners classical --tips rubber,tape --bag flat -n 4 --fidelity pinch --bag-nodes 5x5)
job_state() { scontrol show job "$1" 2>/dev/null | grep -o 'JobState=[A-Z_]*' | head -1 | cut -d= -f2; }
wait_gone() {  # wait_gone JOBID SECONDS: until no task of the job is pending or running
  for _ in $(seq "$2"); do
    [[ -z "$(squeue -h -j "$1" -t PD,R,CG 2>/dev/null)" ]] && return 0
    sleep 1
  done
  return 1
}

cd "$t"
say "clearbag sim sweep ${matrix[*]} --out $t/cluster --slurm --slurm-tasks 4 --slurm-cpus-per-task 1"
"$cli" sim sweep "${matrix[@]}" --out "$t/cluster" --cache "$t/cluster_cache" --slurm --slurm-tasks 4 \
  --slurm-cpus-per-task 1 | tee "$t/submit1.txt" || fail "submission failed"
array=$(cat "$t/cluster/slurm/array_job_id")
final=$(cat "$t/cluster/slurm/final_job_id")

# Cancel task 1 once its first trial is recorded (its second is running then).
for _ in $(seq 150); do
  [[ -s "$t/cluster/shards/1/trials.jsonl" ]] && break
  sleep 1
done
[[ -s "$t/cluster/shards/1/trials.jsonl" ]] || fail "task 1 recorded nothing in 150 s: $(cat "$t"/cluster/slurm/task_*_1.log)"
say "scancel ${array}_1   # task 1, with $(wc -l < "$t/cluster/shards/1/trials.jsonl") of its 2 trials recorded"
scancel "${array}_1"
cp "$t/cluster/shards/1/trials.jsonl" "$t/task1_before.jsonl"
wait_gone "$array" 240 || fail "the array did not end in 240 s"
say "squeue -j $final   # the merge waits on a dependency that can no longer be met"
squeue -j "$final" -o '%i %T %r'
[[ "$(job_state "${array}_1")" == CANCELLED ]] || fail "task 1 is $(job_state "${array}_1"), not CANCELLED"

say "clearbag sim sweep ${matrix[*]} --out $t/cluster --slurm --slurm-tasks 4 --resubmit-failed"
"$cli" sim sweep "${matrix[@]}" --out "$t/cluster" --cache "$t/cluster_cache" --slurm --slurm-tasks 4 \
  --resubmit-failed | tee "$t/submit2.txt" || fail "resubmission failed"
array2=$(cat "$t/cluster/slurm/array_job_id")
final2=$(cat "$t/cluster/slurm/final_job_id")
grep -q "Resubmitting 1 of 4 tasks: 1" "$t/submit2.txt" || fail "expected only task 1 resubmitted"
wait_gone "$final2" 240 || fail "the merge job did not end in 240 s"
[[ "$(job_state "$final2")" == COMPLETED ]] || fail "merge job $final2 is $(job_state "$final2"): $(cat "$t"/cluster/slurm/final_*.log)"
# The resubmitted task kept the record it had and added the missing one.
head -c "$(stat -c %s "$t/task1_before.jsonl")" "$t/cluster/shards/1/trials.jsonl" | cmp -s - "$t/task1_before.jsonl" ||
  fail "task 1's first record changed on resubmission"
[[ $(wc -l < "$t/cluster/shards/1/trials.jsonl") -eq 2 ]] || fail "task 1's shard does not hold its 2 trials"

say "clearbag sim sweep ${matrix[*]} --out $t/local --jobs 1"
"$cli" sim sweep "${matrix[@]}" --out "$t/local" --cache "$t/local_cache" --jobs 1 --quiet > "$t/local.txt" ||
  fail "the local sweep failed"
[[ $(wc -l < "$t/cluster/trials.jsonl") -eq 8 && $(wc -l < "$t/local/trials.jsonl") -eq 8 ]] ||
  fail "expected 8 records each"
say "scripts/compare_records.py local/trials.jsonl cluster/trials.jsonl --ignore settled_from_cache"
python3 "$here/../../scripts/compare_records.py" "$t/local/trials.jsonl" "$t/cluster/trials.jsonl" \
  --ignore settled_from_cache || fail "the merged records differ from the local run's"
say "cmp local/summary.json cluster/summary.json"
cmp "$t/local/summary.json" "$t/cluster/summary.json" || fail "summary.json differs"
say "cat cluster/summary.md"
cat "$t/cluster/summary.md"
say "cat local/summary.md"
cat "$t/local/summary.md"
echo "PASS: merged result of job $final2 equals the local --jobs 1 run (8 records, summary.json)"
