#!/usr/bin/env bash
# deploy/slurm-fleet.sbatch on a real Slurm cluster (Debian's Slurm 22.05) whose nodes are
# network namespaces: one munged (its own key and socket), slurmctld on node0, one slurmd per
# node namespace (each in a UTS namespace named after its node), all on one bridge. Then, as a
# user would, `sbatch` the fleet script from node0:
#   1. a fleet of 3 nodes (learner on node0, 2 actors on each of node1 and node2) trains; the
#      monitor sees all 4 workers; node2's slurmd and every process on node2 are killed mid-run
#      (kill -9) and the learner trains on with node1's actors to the end of its budget (the
#      script asks for --no-kill, so Slurm does not end the job for a lost node);
#   2. a second job is stopped with `scancel` once training runs: every process of the job
#      ends, the learner writes its final weights, and no Fast DDS file is left in /dev/shm.
# Usage: tests/multihost/slurm_fleet.sh BUILD_DIR [--seconds S] [--keep]
# Exit 77 (skipped) when not root, without network namespaces or without Slurm/munge.
set -euo pipefail
root=$(cd "$(dirname "$0")/../.." && pwd)
build_dir=${1:?build dir}; shift
build_dir=$(cd "$build_dir" && pwd)
seconds=45 keep=0
while [[ $# -gt 0 ]]; do
  case "$1" in
    --seconds) seconds=$2; shift 2 ;;
    --keep) keep=1; shift ;;
    *) echo "slurm_fleet: unknown argument $1" >&2; exit 2 ;;
  esac
done
skip() { echo "SKIPPED: $*"; exit 77; }
[[ $(id -u) -eq 0 ]] || skip "needs root (ip netns, Slurm daemons)"
for tool in ip unshare slurmctld slurmd sbatch scancel squeue sinfo munged fast-discovery-server; do
  command -v "$tool" > /dev/null || skip "no $tool (deploy/install-deps.sh --with-reference installs Slurm and munge)"
done
probe="srmtprobe$$"
ip netns add "$probe" 2> /dev/null || skip "cannot create network namespaces"
ip netns del "$probe"

tag=$$
first_job=$((1000000 + tag % 4000000 * 10))
prefix="10.$((100 + tag % 100)).$((tag / 100 % 250 + 1))"
work=$(mktemp -d /tmp/srmt-slurm.XXXXXX)
chmod 755 "$work"
source "$root/tests/multihost/netns_hosts.sh"
names=()
cleanup() {
  set +e
  [[ -f "$work/munged.pid" ]] && kill "$(cat "$work/munged.pid")" 2> /dev/null
  netns_delete_all
  if [[ $keep -eq 0 ]]; then
    rm -rf "$work"
    for n in "${names[@]}"; do rm -rf "$root/runs/$n"; done
    rm -f "${TMPDIR:-/tmp}/srmt-slurm-$first_job.hosts" "${TMPDIR:-/tmp}/srmt-slurm-$((first_job + 1)).hosts"
  else
    echo "slurm_fleet: kept $work"
  fi
}
trap cleanup EXIT
trap 'exit 143' TERM INT

# ---- the nodes
sw="srmt${tag}sw"
netns_switch "$sw"
nodes=(node0 node1 node2)
for i in "${!nodes[@]}"; do netns_join "$sw" "srmt${tag}n$i" "$prefix.$((i + 1))"; done
ns_of() { echo "srmt${tag}n${1#node}"; }

# ---- munge: one key for the cluster, its own socket
mkdir -m 700 "$work/munge"
dd if=/dev/urandom of="$work/munge/munge.key" bs=1024 count=1 status=none
chmod 600 "$work/munge/munge.key"
munged --force --key-file="$work/munge/munge.key" --socket="$work/munge/munge.sock" \
  --pid-file="$work/munged.pid" --log-file="$work/munged.log" --seed-file="$work/munge/seed"

# ---- slurm.conf: no cgroups (proctrack/linuxproc, task/none), no accounting
export SLURM_CONF="$work/slurm.conf"
cat > "$SLURM_CONF" << EOF
ClusterName=srmt-test
# Job ids of this test alone (the sbatch script names its hosts file after the job id).
FirstJobId=$first_job
SlurmctldHost=node0($prefix.1)
AuthType=auth/munge
AuthInfo=socket=$work/munge/munge.sock
CredType=cred/munge
SlurmUser=root
SlurmdUser=root
StateSaveLocation=$work/ctld
SlurmdSpoolDir=$work/slurmd-%n
SlurmctldPidFile=$work/slurmctld.pid
SlurmdPidFile=$work/slurmd-%n.pid
SlurmctldLogFile=$work/slurmctld.log
SlurmdLogFile=$work/slurmd-%n.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
SchedulerType=sched/builtin
MpiDefault=none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
ReturnToService=2
SlurmdTimeout=10
InactiveLimit=0
KillWait=10
NodeName=node0 NodeAddr=$prefix.1 CPUs=$(nproc) RealMemory=1000 State=UNKNOWN
NodeName=node1 NodeAddr=$prefix.2 CPUs=$(nproc) RealMemory=1000 State=UNKNOWN
NodeName=node2 NodeAddr=$prefix.3 CPUs=$(nproc) RealMemory=1000 State=UNKNOWN
PartitionName=test Nodes=node[0-2] Default=YES MaxTime=INFINITE State=UP
EOF
# Debian's 22.05 starts no slurmd without a cgroup plugin; v1 is only loaded, not used.
echo "CgroupPlugin=cgroup/v1" > "$work/cgroup.conf"
mkdir -p "$work/ctld"
on() { local node=$1; shift; ip netns exec "$(ns_of "$node")" "$@"; }
on node0 unshare --uts sh -c "hostname node0; exec slurmctld -i"
for n in "${nodes[@]}"; do on "$n" unshare --uts sh -c "hostname $n; exec slurmd -N $n"; done
idle=0
for _ in $(seq 1 60); do
  idle=$(on node0 sinfo -h -t idle -o %D 2> /dev/null | head -1)
  [[ ${idle:-0} -eq 3 ]] && break
  sleep 0.5
done
[[ ${idle:-0} -eq 3 ]] || { echo "FAIL: the cluster did not come up"; tail -5 "$work"/*.log; exit 1; }
on node0 sinfo
echo "slurm_fleet: 3 nodes idle"

fail=0
check() { if eval "$2"; then echo "ok: $1"; else echo "FAIL: $1"; fail=1; fi; }
sets=(--set env.bottleneck_min_length=3 --set env.bottleneck_max_length=8
      --set sampling.batch_size=2048 --set sampling.num_batches_per_epoch=4
      --set experiment.seed=1)
# new_run NAME: runs/NAME becomes this test's (removed at the end); one that exists already
# is someone else's, and the test stops rather than touch it.
new_run() {
  [[ ! -e "$root/runs/$1" ]] || { echo "FAIL: runs/$1 exists already"; exit 1; }
  names+=("$1")
}
# submit NAME SECONDS: sbatch the fleet script from node0 (as a user on the login node) with
# run folder runs/NAME; prints the job id.
submit() {
  (cd "$root" && SRMT_BUILD_DIR="$build_dir" ACTORS_PER_NODE=2 ENVS_PER_ACTOR=16 \
    on node0 sbatch --parsable --nodes=3 --output="$work/job-%j.out" \
    deploy/slurm-fleet.sbatch --name "$1" --max-seconds "$2" --domain $((tag % 200 + 10)) \
    --port $((20000 + tag % 20000)) "${sets[@]}")
}
job_state() { on node0 squeue -h -j "$1" -o %T 2> /dev/null || true; }
wait_version() {  # wait_version RUN N S: the learner's log shows weights version >= N (S s)
  for _ in $(seq 1 $(($3 * 2))); do
    v=$(grep -ho 'version=[0-9]*' "$root/runs/$1/learner.log" 2> /dev/null | tail -1 | cut -d= -f2)
    [[ ${v:-0} -ge $2 ]] && return 0
    sleep 0.5
  done
  return 1
}
shm_files() { ls /dev/shm 2> /dev/null | grep -E '^(sem\.)?(fastrtps_|fastdds_|fast_datasharing_)' | sort || true; }
shm_files > "$work/shm-before.txt"

# ---- 1. train across the nodes; node2 dies mid-run
run="slurmtest-$tag-1"
new_run "$run"
job=$(submit "$run" "$seconds")
echo "slurm_fleet: job $job ($run)"
check "the job runs on 3 nodes" 'for _ in $(seq 1 40); do [[ $(job_state $job) == RUNNING ]] && break; sleep 0.5; done; [[ $(on node0 squeue -h -j $job -o %D) -eq 3 ]]'
check "training started (weights version >= 3)" 'wait_version "$run" 3 90'
sleep 6
kill_at=$(date +%s.%N)
version_at_kill=$(grep -ho 'version=[0-9]*' "$root/runs/$run/learner.log" | tail -1 | cut -d= -f2)
kill -9 "$(cat "$work/slurmd-node2.pid")"
for p in $(ip netns pids "$(ns_of node2)"); do kill -9 "$p" 2> /dev/null || true; done
echo "slurm_fleet: node2's slurmd and processes killed at version $version_at_kill"
for _ in $(seq 1 $((seconds * 2 + 120))); do
  [[ -z "$(job_state "$job")" ]] && break
  sleep 0.5
done
check "the job ended by itself" '[[ -z "$(job_state "$job")" ]]'
done_line=$(grep -h "learner done" "$root/runs/$run"/learner*.log | tail -1 || true)
echo "learner: $done_line"
updates=$(sed -n 's/.* \([0-9]*\) updates.*/\1/p' <<< "$done_line")
check "the learner trained to the end of its budget" '[[ -n "$done_line" ]]'
check "and on after node2 died (version $version_at_kill at the kill, $updates at the end)" \
  '[[ ${updates:-0} -ge $((version_at_kill + 5)) ]]'
workers_seen=$(python3 - "$root/runs/$run/monitor.jsonl" << 'EOF'
import json, sys
seen = set()
for line in open(sys.argv[1]):
    try:
        r = json.loads(line)
    except ValueError:
        continue
    if r.get("kind") == "status" and r["from"]["role"] == "actor":
        seen.add(r["counters"].get("worker_id"))
print(len(seen))
EOF
)
check "the monitor saw all 4 workers ($workers_seen)" '[[ $workers_seen -eq 4 ]]'
for w in 0 1; do
  chunks=$(python3 -c "import json; print(json.load(open('$root/runs/$run/learner/fleet.json'))['workers'].get('$w',{}).get('chunks',0))" 2> /dev/null || echo 0)
  check "node1's worker $w sent chunks ($chunks)" '[[ $chunks -gt 0 ]]'
done
grep -h "actor .* done" "$root/runs/$run"/actor-node1-*.log || true

# ---- 2. scancel
on node2 unshare --uts sh -c "hostname node2; exec slurmd -N node2"
for _ in $(seq 1 60); do
  [[ $(on node0 sinfo -h -t idle -o %D | head -1) -eq 3 ]] && break
  sleep 0.5
done
run="slurmtest-$tag-2"
new_run "$run"
job=$(submit "$run" 600)
echo "slurm_fleet: job $job ($run), to be cancelled"
check "the second job trains (weights version >= 3)" 'wait_version "$run" 3 120'
on node0 scancel "$job"
cancelled_at=$(date +%s)
for _ in $(seq 1 120); do
  [[ -z "$(job_state "$job")" ]] && break
  sleep 0.5
done
check "scancel ended the job ($(($(date +%s) - cancelled_at)) s)" '[[ -z "$(job_state "$job")" ]]'
left=""
for n in "${nodes[@]}"; do
  for p in $(ip netns pids "$(ns_of "$n")"); do
    c=$(tr '\0' ' ' < "/proc/$p/cmdline" 2> /dev/null | cut -c1-80)
    [[ "$c" == *srmt_* || "$c" == *fast-discovery-server* || "$c" == *slurmstepd* ]] && left+=" [$n: $c]"
  done
done
check "no process of the job is left on any node${left}" '[[ -z "$left" ]]'
check "the learner wrote its final weights on scancel" '[[ -f "$root/runs/$run/learner/final.safetensors" ]]'
shm_files > "$work/shm-after.txt"
new_shm=$(comm -13 "$work/shm-before.txt" "$work/shm-after.txt" | tr '\n' ' ')
check "no Fast DDS file left in /dev/shm${new_shm:+ ($new_shm)}" '[[ -z "$new_shm" ]]'

if [[ $fail -ne 0 ]]; then
  for f in "$work"/job-*.out "$work/slurmctld.log"; do echo "---- $f"; tail -15 "$f"; done
  for f in "$root/runs/$run"/learner.log; do echo "---- $f"; tail -5 "$f"; done
  exit 1
fi
echo "slurm_fleet: passed"
