#!/usr/bin/env bash
# A fleet over network namespaces as hosts: a "switch" namespace with a bridge, a learner
# namespace and N actor namespaces joined to it by veth pairs (created inside the namespaces,
# nothing in the root namespace), UDP only through a Fast DDS Discovery Server in the
# learner's namespace, started by deploy/launch-fleet.sh with SRMT_FLEET_RUN_ON="ip netns exec".
# Checks that training proceeds (weights versions advance, every actor's chunks arrive) and
# that the traffic crossed the namespaces' links; prints agent-steps/s.
#
# Usage: tests/multihost/netns_fleet.sh BUILD_DIR [--actors N] [--seconds S] [--envs E]
#          [--loss PCT] [--link-down-at T --link-down-for D] [--secure] [--keep]
#   --loss PCT: packet loss on the first actor's link, outgoing frames, for the whole run (tc
#     netem; where the kernel has no netem, nftables' netdev egress hook with numgen)
#   --link-down-at T --link-down-for D: the first actor's link down at T s for D s, then up;
#     checks that it rejoins (sends chunks again) without a restart
#   --max-message-size B: passed to launch-fleet.sh (UDP datagrams of at most B bytes)
#   --kill-learner-at T: kill -9 the learner at T s; the launcher (--restart-learner) starts it
#     again with --resume; checks that versions go on from its checkpoint and the actors follow
# Exit 77 (skipped) when not root or without network namespaces.
set -euo pipefail
root=$(cd "$(dirname "$0")/../.." && pwd)
build_dir=${1:?build dir}; shift
build_dir=$(cd "$build_dir" && pwd)
actors=2 seconds=60 envs=16 loss=0 down_at=0 down_for=0 secure=() keep=0 kill_at=0 mms=()
while [[ $# -gt 0 ]]; do
  case "$1" in
    --actors) actors=$2; shift 2 ;;
    --seconds) seconds=$2; shift 2 ;;
    --envs) envs=$2; shift 2 ;;
    --loss) loss=$2; shift 2 ;;
    --link-down-at) down_at=$2; shift 2 ;;
    --link-down-for) down_for=$2; shift 2 ;;
    --secure) secure=(--secure); shift ;;
    --kill-learner-at) kill_at=$2; shift 2 ;;
    --max-message-size) mms=(--max-message-size "$2"); shift 2 ;;
    --keep) keep=1; shift ;;
    *) echo "netns_fleet: unknown argument $1" >&2; exit 2 ;;
  esac
done
skip() { echo "SKIPPED: $*"; exit 77; }
source "$root/tests/multihost/netns_hosts.sh"
netns_require
probe="srmtprobe$$"
ip netns add "$probe"
# --loss: tc netem where the kernel has sch_netem, else nftables' random drop (numgen), which
# kernels without netem (this project's CI machine) usually have.
loss_with=""
if [[ $loss != 0 ]]; then
  if ip netns exec "$probe" tc qdisc add dev lo root netem loss 1% 2> /dev/null; then
    loss_with=netem
  elif [[ ! $loss =~ ^[0-9]+$ ]]; then
    ip netns del "$probe"
    skip "--loss $loss: without tc netem (sch_netem) only whole percentages work (nftables numgen)"
  elif command -v nft > /dev/null &&
       ip netns exec "$probe" nft add table netdev srmtprobe 2> /dev/null &&
       ip netns exec "$probe" nft add chain netdev srmtprobe out \
         '{ type filter hook egress device "lo" priority 0; }' 2> /dev/null &&
       ip netns exec "$probe" nft add rule netdev srmtprobe out numgen random mod 100 lt 1 drop \
         2> /dev/null; then
    loss_with=nft
  else
    ip netns del "$probe"
    skip "neither tc netem (sch_netem) nor nftables numgen is available for --loss"
  fi
fi
ip netns del "$probe"

tag=$$
subnet="10.$((100 + tag % 100)).$((tag / 100 % 250)).0"
prefix=${subnet%.0}
sw="srmt${tag}sw" learner_ns="srmt${tag}l"
cleanup() {
  # Whatever still runs in the namespaces (a fleet the launcher could not stop) ends with them.
  netns_delete_all
  [[ $keep -eq 1 ]] || rm -rf "$root/runs/$name"
}
name="netns-$tag"
trap cleanup EXIT
trap 'exit 143' TERM INT

netns_switch "$sw"
netns_join "$sw" "$learner_ns" "$prefix.1"
hosts="$(mktemp)"
echo "$learner_ns learner 1 0 $prefix.1" > "$hosts"
namespaces=("$sw" "$learner_ns")
for i in $(seq 1 "$actors"); do
  netns_join "$sw" "srmt${tag}a$i" "$prefix.$((10 + i))"
  namespaces+=("srmt${tag}a$i")
  echo "srmt${tag}a$i actor 1 $envs" >> "$hosts"
done
first_actor="srmt${tag}a1"
# One UDP datagram from the first actor's namespace to the learner's (no ping here).
ip netns exec "$learner_ns" timeout 10 python3 -c "
import socket; s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM); s.bind(('$prefix.1', 9))
s.settimeout(8); s.recvfrom(16)" &
probe_pid=$!
sleep 0.5
ip netns exec "$first_actor" python3 -c "
import socket, time
s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
for _ in range(12): s.sendto(b'x', ('$prefix.1', 9)); time.sleep(0.3)"
wait "$probe_pid" || { echo "FAIL: the namespaces cannot reach each other"; exit 1; }
if [[ $loss_with == netem ]]; then
  ip netns exec "$first_actor" tc qdisc add dev eth0 root netem loss "$loss%"
  echo "netns_fleet: $loss% packet loss (tc netem) on $first_actor's link, outgoing"
elif [[ $loss_with == nft ]]; then
  # As netem would: each frame leaving the actor's link (after IP fragmentation: the netdev
  # egress hook) is dropped with probability loss%; a second rule counts the frames passed.
  ip netns exec "$first_actor" nft -f - << NFT
table netdev srmtloss {
  chain egress {
    type filter hook egress device "eth0" priority 0;
    numgen random mod 100 lt $loss counter drop
    counter accept
  }
}
NFT
  echo "netns_fleet: $loss% packet loss (nftables netdev egress) on $first_actor's link, outgoing"
fi

# The tests/learner/trainer settings, one batch shared by the actors.
sets=(--set env.bottleneck_min_length=3 --set env.bottleneck_max_length=8
      --set sampling.batch_size=2048 --set sampling.num_batches_per_epoch=4
      --set sampling.shuffle_minibatches=true --set experiment.seed=1)
if [[ $down_for -gt 0 ]]; then
  (
    sleep "$down_at"
    ip -n "$first_actor" link set eth0 down
    date +%s.%N > "$root/runs/$name/link-down.t"
    echo "netns_fleet: $first_actor link down"
    sleep "$down_for"
    ip -n "$first_actor" link set eth0 up
    date +%s.%N > "$root/runs/$name/link-up.t"
    echo "netns_fleet: $first_actor link up"
  ) &
fi
extra=()
if [[ $kill_at -gt 0 ]]; then
  sets+=(--set experiment.save_every_sec=5)
  extra+=(--restart-learner)
  (
    sleep "$kill_at"
    kill -9 "$(cat "$root/runs/$name/learner.pid")"
    echo "netns_fleet: learner killed (kill -9)"
  ) &
fi
if [[ ${#secure[@]} -gt 0 ]]; then
  mkdir -p "$root/runs/$name"
  "$root/deploy/security/make-certs.sh" "$root/runs/$name/certs" > /dev/null
  export SRMT_FLEET_SECURITY_DIR="$root/runs/$name/certs"
fi
SRMT_FLEET_RUN_ON="ip netns exec" SRMT_BUILD_DIR="$build_dir" \
  "$root/deploy/launch-fleet.sh" "$hosts" --name "$name" --domain $((tag % 200 + 10)) \
  --port $((20000 + tag % 20000)) --max-seconds "$seconds" "${sets[@]}" --monitor "${secure[@]}" "${mms[@]}" "${extra[@]}" \
  --actor-arg --sync-patience --actor-arg 2 || echo "netns_fleet: the launcher exited with $?"
wait
run="$root/runs/$name"
fail=0
check() { if eval "$2"; then echo "ok: $1"; else echo "FAIL: $1"; fail=1; fi; }
done_line=$(grep -h "learner done" "$run"/learner*.log | tail -1 || true)
echo "learner: $done_line"
updates=$(sed -n 's/.* \([0-9]*\) updates.*/\1/p' <<< "$done_line")
rate=$(sed -n 's/.*(\([0-9.e+]*\) agent-steps\/s).*/\1/p' <<< "$done_line")
check "the learner finished its budget" '[[ -n "$done_line" ]]'
check "weights versions advanced ($updates updates)" '[[ ${updates:-0} -ge 3 ]]'
for w in $(seq 0 $((actors - 1))); do
  chunks=$(python3 -c "import json,sys; print(json.load(open('$run/learner/fleet.json'))['workers'].get('$w',{}).get('chunks',0))" 2> /dev/null || echo 0)
  check "worker $w's chunks reached the learner ($chunks)" '[[ $chunks -gt 0 ]]'
done
for ns in "${namespaces[@]:1}"; do
  read -r rx tx < <(ip -n "$ns" -s -j link show eth0 |
    python3 -c "import json,sys; s=json.load(sys.stdin)[0]['stats64']; print(s['rx']['bytes'], s['tx']['bytes'])")
  echo "link of $ns: rx $((rx / 1024)) KiB, tx $((tx / 1024)) KiB"
  check "$ns sent over its link" '[[ $tx -gt 100000 ]]'
done
if [[ $loss_with == nft ]]; then
  # Dropped frames against those that passed: the loss really happened, at the rate asked.
  read -r dropped passed < <(ip netns exec "$first_actor" nft list table netdev srmtloss |
    sed -n 's/.*counter packets \([0-9]*\).*/\1/p' | paste -sd' ')
  echo "lossy link: $dropped of $((dropped + passed)) outgoing frames dropped" \
    "($(awk -v d="$dropped" -v p="$passed" 'BEGIN {printf "%.1f", 100 * d / (d + p + 1)}')%)"
  check "packets were dropped on the lossy link ($dropped)" '[[ ${dropped:-0} -gt 0 ]]'
fi
if [[ $loss != 0 ]]; then
  # The lossy actor still delivered chunks (checked per worker above) and trained along.
  chunks0=$(python3 -c "import json; print(json.load(open('$run/learner/fleet.json'))['workers'].get('0',{}).get('chunks',0))" 2> /dev/null || echo 0)
  chunks1=$(python3 -c "import json; print(json.load(open('$run/learner/fleet.json'))['workers'].get('1',{}).get('chunks',0))" 2> /dev/null || echo 0)
  echo "chunks from the lossy actor (worker 0): $chunks0; from worker 1: $chunks1"
fi
if [[ $down_for -gt 0 ]]; then
  # The cut-off actor's progress lines: agent-steps before the cut, at the link-up, at the end.
  log=$(ls "$run"/actor-"$first_actor"-1.log)
  up=$(cat "$run/link-up.t" 2> /dev/null || echo 0)
  final=$(python3 -c "import json; print(json.load(open('$run/actors/actor-0.json'))['chunks_sent'])" 2> /dev/null || echo 0)
  at_up=$(python3 - "$run/monitor.jsonl" "$up" <<'PY'
import json, sys
up = float(sys.argv[2]); best = 0
for line in open(sys.argv[1]):
    r = json.loads(line)
    if r.get("kind") == "status" and r["from"]["role"] == "actor" and r["counters"].get("worker_id") == 0 and r["t"] <= up:
        best = r["counters"].get("agent_steps", 0)
print(best)
PY
)
  last=$(python3 - "$run/monitor.jsonl" <<'PY'
import json, sys
best = 0
for line in open(sys.argv[1]):
    r = json.loads(line)
    if r.get("kind") == "status" and r["from"]["role"] == "actor" and r["counters"].get("worker_id") == 0:
        best = r["counters"].get("agent_steps", 0)
print(best)
PY
)
  sessions=$(python3 -c "import json; print(json.load(open('$run/actors/actor-0.json')).get('sessions', '?'))" 2> /dev/null || echo '?')
  echo "cut-off actor: agent-steps $at_up at link-up, $last at the end; chunks sent $final; sessions $sessions"
  check "the cut-off actor rejoined and sent again after the link came back" '[[ $last -gt $at_up ]]'
  grep -h "learner gone\|new learner" "$log" || true
fi
if [[ $kill_at -gt 0 ]]; then
  resumed=$(sed -n 's/.*weights version \([0-9]*\)).*/\1/p' "$run/learner-r1.log" 2> /dev/null | head -1)
  final=$(python3 -c "import json; print(json.load(open('$run/learner/summary.json'))['version'])" 2> /dev/null || echo 0)
  echo "learner killed at ${kill_at}s, resumed from v${resumed:-?}, finished at v$final"
  check "the learner was restarted with --resume from a checkpoint" '[[ -n "$resumed" ]]'
  check "versions went on after the resume (v$resumed -> v$final)" '[[ $final -gt ${resumed:-0} ]]'
  for w in $(seq 0 $((actors - 1))); do
    s=$(python3 -c "import json; print(json.load(open('$run/actors/actor-$w.json'))['sessions'])" 2> /dev/null || echo 0)
    check "actor $w followed the new learner without a restart (sessions $s)" '[[ $s -ge 2 ]]'
  done
fi
echo "RESULT actors=$actors envs=$envs loss=$loss max_message_size=${mms[1]:-default} down_for=$down_for agent_steps_per_s=${rate:-0} updates=${updates:-0}"
[[ $fail -eq 0 ]] && echo "PASSED" || echo "FAILED (logs: $run, kept with --keep)"
exit $fail
