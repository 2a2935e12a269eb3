#!/usr/bin/env bash
# The data-parallel learner over MPI (Debian's OpenMPI) on two hosts that are network
# namespaces on one bridge: mpirun runs in host0 and starts rank 1 in host1 through a launch
# agent (`ip netns exec`, where a cluster would use ssh or Slurm); the ranks talk TCP over the
# bridge only (btl tcp,self).
#   1. srmt_train on 2 ranks (--threads 2 --rank-workers 1: rank 0 in host0 with the actors,
#      rank 1 in host1) ends with final weights bitwise equal to one process with --threads 2.
#   2. A longer 2-rank run, checkpointing after every update; rank 1 in host1 is killed
#      (kill -9) mid-run: mpirun ends the job within seconds, nothing of it is left running in
#      either host, and the newest checkpoint resumes on 2 ranks to the budget, where the final
#      weights are bitwise those of the uninterrupted one-process run.
#   3. SIGTERM to mpirun ends a 2-rank run as a budget would (final weights, summary.json).
#   4. srmt_learner on 2 ranks (rank 1 in host1) with two unchanged srmt_actor processes in
#      host0 sending to rank 0 over DDS trains to its budget.
# Usage: tests/multihost/mpi_learner.sh BUILD_DIR [--keep]
# Exit 77 (skipped) when not root, without network namespaces or without mpirun.
set -euo pipefail
root=$(cd "$(dirname "$0")/../.." && pwd)
build_dir=${1:?build dir}; shift
build_dir=$(cd "$build_dir" && pwd)
keep=0
[[ "${1:-}" == "--keep" ]] && keep=1
skip() { echo "SKIPPED: $*"; exit 77; }
[[ $(id -u) -eq 0 ]] || skip "needs root (ip netns)"
for tool in ip mpirun; do
  command -v "$tool" > /dev/null || skip "no $tool (deploy/install-deps.sh installs OpenMPI)"
done
probe="srmtprobe$$"
ip netns add "$probe" 2> /dev/null || skip "cannot create network namespaces"
ip netns del "$probe"

train="$build_dir/learner/trainer/cli/srmt_train"
[[ -x "$train" ]] || { echo "mpi_learner: no $train" >&2; exit 1; }
tag=$$
prefix="10.$((100 + tag % 100)).$((tag / 100 % 250 + 1))"
work=$(mktemp -d /tmp/srmt-mpi.XXXXXX)
source "$root/tests/multihost/netns_hosts.sh"
cleanup() {
  set +e
  netns_delete_all
  if [[ $keep -eq 0 ]]; then rm -rf "$work"; else echo "mpi_learner: kept $work"; fi
}
trap cleanup EXIT
trap 'exit 143' TERM INT
fail() {
  echo "FAIL: $*" >&2
  for f in "$work"/*.log; do echo "--- $f" >&2; tail -20 "$f" >&2; done
  exit 1
}

sw="srmt${tag}msw" h0="srmt${tag}h0" h1="srmt${tag}h1"
netns_switch "$sw"
netns_join "$sw" "$h0" "$prefix.1"
netns_join "$sw" "$h1" "$prefix.2"

# The launch agent mpirun calls as it would call ssh: agent HOST COMMAND...; the host names
# are the namespaces' addresses (mpirun in host0 starts its own ranks itself).
cat > "$work/netns-agent" << EOF
#!/bin/sh
host=\$1; shift
case "\$host" in
  $prefix.1) ns=$h0 ;;
  $prefix.2) ns=$h1 ;;
  *) echo "netns-agent: unknown host \$host" >&2; exit 255 ;;
esac
exec ip netns exec "\$ns" /bin/sh -c "\$*"
EOF
chmod +x "$work/netns-agent"

export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
mpi=(mpirun -n 2 --host "$prefix.1:1,$prefix.2:1" --mca plm_rsh_agent "$work/netns-agent"
     --mca btl tcp,self --mca btl_tcp_if_include "$prefix.0/24"
     --mca oob_tcp_if_include "$prefix.0/24" -x PATH)
config="$root/deploy/configs/bottleneck-sparse-srmt.yaml"
small=(--config "$config" --threads 2 --set sampling.num_workers=1 --set sampling.batch_size=1024
       --set sampling.num_batches_per_epoch=2 --progress-every 1)
in_h0() { ip netns exec "$h0" "$@"; }  # (background jobs call ip directly: $! is mpirun)
cd "$work"

# ---- 1. two ranks on two hosts = one process
"$train" "${small[@]}" --run-dir one --max-env-steps 60000 > one.log 2>&1 || fail "one process"
in_h0 "${mpi[@]}" "$train" "${small[@]}" --rank-workers 1 --run-dir two --max-env-steps 60000 \
  > two.log 2>&1 || fail "two ranks"
grep -q "data parallel: 2 ranks" two.log || fail "rank 0 did not say it trains with 2 ranks"
grep -q "srmt_train rank 1 of 2: trained" two.log || fail "rank 1 did not train"
updates=$(python3 -c "import json;print(json.load(open('two/summary.json'))['version'])")
cmp one/final.safetensors two/final.safetensors || fail "2 ranks differ from one process"
echo "ok: 2 ranks over 2 namespace hosts = 1 process, bit for bit ($updates updates)"

# ---- 2. a rank killed, the run resumed
budget=400000
"$train" "${small[@]}" --run-dir whole --max-env-steps $budget --checkpoint-every-s 0 \
  > whole.log 2>&1 || fail "uninterrupted one-process run"
ip netns exec "$h0" "${mpi[@]}" "$train" "${small[@]}" --rank-workers 1 --run-dir killed \
  --max-env-steps $budget --checkpoint-every-s 0 > killed.log 2>&1 &
job=$!
rank1=
for _ in $(seq 300); do
  n=$(ls killed/checkpoints 2> /dev/null | grep -c '^ckpt-' || true)
  for p in $(ip netns pids "$h1"); do
    [[ "$(cat /proc/$p/comm 2> /dev/null)" == srmt_train ]] && rank1=$p
  done
  [[ $n -ge 3 && -n "$rank1" ]] && break
  sleep 0.2
done
[[ -n "$rank1" ]] || fail "no srmt_train rank in host1"
[[ $n -ge 3 ]] || fail "no checkpoints while 2 ranks train"
kill -9 "$rank1"
t0=$(date +%s.%N)
rc=0
timeout 60 tail --pid=$job -f /dev/null || fail "mpirun still runs 60 s after rank 1 was killed"
wait $job || rc=$?
ended=$(python3 -c "print(round($(date +%s.%N) - $t0, 1))")
[[ $rc -ne 0 ]] || fail "mpirun returned 0 after a rank was killed"
for ns in "$h0" "$h1"; do
  left=$(ip netns pids "$ns" | xargs -r -n1 -I{} cat /proc/{}/comm 2> /dev/null |
    grep -cE 'srmt_train|orted|mpirun' || true)
  [[ $left -eq 0 ]] || fail "$left processes of the job left in $ns"
done
newest=$(ls killed/checkpoints | grep '^ckpt-' | tail -1)
echo "ok: rank 1 killed; mpirun ended in $ended s (exit $rc); newest checkpoint $newest"
in_h0 "${mpi[@]}" "$train" --resume killed --max-env-steps $budget > resumed.log 2>&1 ||
  fail "the 2-rank resume"
grep -q "resuming" resumed.log || fail "did not resume"
cmp whole/final.safetensors killed/final.safetensors ||
  fail "killed and resumed on 2 ranks differs from the uninterrupted one-process run"
echo "ok: resumed on 2 ranks from $newest; final weights = the uninterrupted run's, bit for bit"

# ---- 3. SIGTERM to mpirun: rank 0 ends the run as at a budget
ip netns exec "$h0" "${mpi[@]}" "$train" "${small[@]}" --rank-workers 1 --run-dir stopped \
  --max-env-steps 100000000 > stopped.log 2>&1 &
job=$!
for _ in $(seq 300); do
  grep -q "steps" stopped.log 2> /dev/null && [[ -f stopped/metrics.jsonl ]] &&
    [[ $(wc -l < stopped/metrics.jsonl) -ge 3 ]] && break
  sleep 0.2
done
kill -TERM "$job"
timeout 60 tail --pid=$job -f /dev/null || fail "mpirun still runs 60 s after SIGTERM"
wait $job || true
[[ -f stopped/final.safetensors && -f stopped/summary.json ]] ||
  fail "no final weights or summary after SIGTERM"
grep -q "srmt_train rank 1 of 2: trained" stopped.log || fail "rank 1 did not end normally"
echo "ok: SIGTERM to mpirun ended the 2-rank run with its final weights and summary"
# ---- 4. a DDS fleet whose learner has 2 ranks
learner="$build_dir/learner/fleet/srmt_learner" actor="$build_dir/actor/process/srmt_actor"
fleet=(--config "$root/deploy/configs/bottleneck-directional-srmt.yaml"
       --set sampling.batch_size=2048 --set sampling.num_batches_per_epoch=4
       --set sampling.num_workers=2 --set sampling.num_envs_per_worker=16
       --experiment "mpi$tag" --domain $((tag % 200 + 10)) --profile "$root/deploy/profiles/local.xml")
ip netns exec "$h0" "${mpi[@]}" "$learner" "${fleet[@]}" --threads 2 --rank-workers 1 \
  --max-env-steps 150000 --run-dir fleet > fleet.log 2>&1 &
job=$!
in_h0 "$actor" "${fleet[@]}" --worker-id 0 > actor0.log 2>&1 &
a0=$!
in_h0 "$actor" "${fleet[@]}" --worker-id 1 > actor1.log 2>&1 &
a1=$!
timeout 180 tail --pid=$job -f /dev/null || fail "the 2-rank fleet learner did not end in 180 s"
wait $job || fail "the 2-rank fleet learner failed"
wait $a0 $a1 2> /dev/null || true
grep -q "srmt_learner rank 1 of 2: trained" fleet.log || fail "srmt_learner rank 1 did not train"
version=$(python3 -c "import json;print(json.load(open('fleet/summary.json'))['version'])")
[[ $version -ge 5 && -f fleet/final.safetensors ]] || fail "the fleet trained $version updates"
echo "ok: srmt_learner on 2 ranks over 2 hosts with 2 actors over DDS: $version updates"
echo "PASS"
