#!/usr/bin/env bash
# A fleet past one rack, by simulation: H network-namespace hosts with P srmt_actor processes
# each (tiny Bottleneck environments, so two cores carry 128 of them), and a learner host with
# srmt_learner, the Discovery Server and srmt_monitor, all on one bridge (a "switch"
# namespace, multicast snooping on, as a managed L2 switch), started by deploy/launch-fleet.sh.
# The same hosts run the fleet three times: weights by unicast (one copy per actor), by
# multicast (deploy/launch-fleet.sh --weights-multicast), and through a relay actor per host
# (--weights-relay: one copy per host, passed on through shared memory). Each run measures
#   - the time until every actor had its first weights (discovery and matching done),
#   - chunks per second into the learner, and chunks lost (sequence gaps at the learner plus
#     chunks the actors gave up on: none allowed),
#   - the time for a weights version to reach every actor (arrival at the last actor minus the
#     learner's publish time, per version; all namespaces share one clock),
#   - the bytes the learner's link sends per weights version, against one copy of the weights
#     per host and per actor (counted from the learner's interface over a window with every
#     actor matched),
#   - the monitor listing every actor,
# in the multicast run one actor host is cut off (link down) and must rejoin: its actors get
# weights again and send chunks again, without a restart; in the relay run one host's relay
# actor is killed and the host's other actors must take the weights from the learner.
#
# Usage: tests/multihost/netns_scale.sh BUILD_DIR [--hosts H] [--per-host P] [--seconds S]
#          [--window W] [--cut-for D] [--modes "unicast multicast relay"] [--keep]
# Prints a table and RESULT lines; exit 1 on a failed check, 77 (skipped) when not root or
# without network namespaces.
set -euo pipefail
root=$(cd "$(dirname "$0")/../.." && pwd)
build_dir=${1:?build dir}; shift
build_dir=$(cd "$build_dir" && pwd)
hosts=16 per_host=8 seconds=150 window=20 cut_for=15 modes="unicast multicast relay" keep=0
while [[ $# -gt 0 ]]; do
  case "$1" in
    --hosts) hosts=$2; shift 2 ;;
    --per-host) per_host=$2; shift 2 ;;
    --seconds) seconds=$2; shift 2 ;;
    --window) window=$2; shift 2 ;;
    --cut-for) cut_for=$2; shift 2 ;;
    --modes) modes=$2; shift 2 ;;
    --keep) keep=1; shift ;;
    *) echo "netns_scale: unknown argument $1" >&2; exit 2 ;;
  esac
done
source "$root/tests/multihost/netns_hosts.sh"
netns_require
actors=$((hosts * per_host))

tag=$$
prefix="10.$((100 + tag % 100)).$((tag / 100 % 250))"
sw="srmt${tag}sw" learner_ns="srmt${tag}l"
names=()
cleanup() {
  netns_delete_all
  rm -f "${hosts_file:-}" "${run_on:-}"
  if [[ $keep -eq 0 ]]; then for n in "${names[@]}"; do rm -rf "$root/runs/$n"; done; fi
}
trap cleanup EXIT
trap 'exit 143' TERM INT

netns_switch "$sw"
ip -n "$sw" link set br0 type bridge mcast_snooping 1 mcast_querier 1
netns_join "$sw" "$learner_ns" "$prefix.1"
hosts_file="$(mktemp)"
echo "$learner_ns learner 1 0 $prefix.1" > "$hosts_file"
for h in $(seq 1 "$hosts"); do
  netns_join "$sw" "srmt${tag}h$h" "$prefix.$((10 + h))"
  echo "srmt${tag}h$h actor $per_host 1" >> "$hosts_file"
done
cut_ns="srmt${tag}h$hosts"  # the last host is the one cut off
# Commands on a host: `ip netns exec`, and on the actor hosts at nice 19. The namespaces share
# two cores, so without it the learner's threads get 1/130 of them and its socket overflows
# (measured: 2 million datagrams dropped, one update in 150 s); on a real fleet the learner's
# host is its own.
run_on="$(mktemp)"
cat > "$run_on" << EOF
#!/bin/sh
host=\$1; shift
[ "\$host" = "$learner_ns" ] && exec ip netns exec "\$host" "\$@"
exec ip netns exec "\$host" nice -n 19 "\$@"
EOF
chmod +x "$run_on"
tx_bytes() { ip -n "$1" -s -j link show eth0 | python3 -c "import json,sys; print(json.load(sys.stdin)[0]['stats64']['tx']['bytes'])"; }

# The tests/learner/trainer settings: a batch of one chunk per actor (rollout 8 x 2 agents).
sets=(--set env.bottleneck_min_length=3 --set env.bottleneck_max_length=8
      --set sampling.batch_size=$((16 * actors)) --set sampling.num_batches_per_epoch=4
      --set sampling.shuffle_minibatches=true --set experiment.seed=1)
fail=0
check() { if eval "$2"; then echo "ok: $1"; else echo "FAIL: $1"; fail=1; fi; }
summary=()
for mode in $modes; do
  name="netns-scale-$tag-$mode"
  names+=("$name")
  run="$root/runs/$name"
  mkdir -p "$run"
  extra=()
  [[ $mode == multicast ]] && extra=(--weights-multicast 239.255.$((tag % 250)).1)
  [[ $mode == relay ]] && extra=(--weights-relay)
  echo "netns_scale: $mode run: $actors actors on $hosts hosts, $seconds s"
  t_launch=$(date +%s.%N)
  SRMT_FLEET_RUN_ON="$run_on" SRMT_BUILD_DIR="$build_dir" \
    "$root/deploy/launch-fleet.sh" "$hosts_file" --name "$name" --domain $((tag % 200 + 10)) \
    --port $((20000 + tag % 20000)) --max-seconds "$seconds" "${sets[@]}" --monitor \
    "${extra[@]}" \
    --actor-arg --sync-patience --actor-arg 5 \
    > "$run/launcher.log" 2>&1 &
  launcher=$!
  # Until every actor ran on weights (its first_weights line).
  matched=0
  while kill -0 "$launcher" 2> /dev/null; do
    matched=$(cat "$run"/actor-*.log 2> /dev/null | grep -c "first_weights=" || true)
    [[ $matched -ge $actors ]] && break
    sleep 1
  done
  t_all=$(date +%s.%N)
  echo "netns_scale: $matched of $actors actors on weights after $(awk -v a="$t_launch" -v b="$t_all" 'BEGIN {printf "%.1f", b - a}') s"
  # The learner link's bytes over a window with every actor matched.
  tx_a=$(tx_bytes "$learner_ns"); t_a=$(date +%s.%N)
  sleep "$window"
  tx_b=$(tx_bytes "$learner_ns"); t_b=$(date +%s.%N)
  if [[ $mode == multicast && $cut_for -gt 0 ]]; then
    ip -n "$cut_ns" link set eth0 down
    t_down=$(date +%s.%N)
    echo "netns_scale: $cut_ns cut off"
    sleep "$cut_for"
    ip -n "$cut_ns" link set eth0 up
    t_up=$(date +%s.%N)
    echo "netns_scale: $cut_ns back"
  fi
  t_kill=0
  if [[ $mode == relay ]]; then
    # The first host's relay actor killed: its host's other actors must turn to the learner.
    kill -9 "$(cat "$run/actor-srmt${tag}h1-1.pid")"
    t_kill=$(date +%s.%N)
    echo "netns_scale: the relay actor of srmt${tag}h1 killed (kill -9)"
  fi
  rc=0
  wait "$launcher" || rc=$?
  check "$mode: the launcher exited 0 (it exited $rc)" '[[ $rc -eq 0 ]]'
  check "$mode: every actor had weights before the window ($matched of $actors)" '[[ $matched -ge $actors ]]'
  read -r line < <(python3 - "$run" "$actors" "$per_host" "$hosts" "$t_launch" "$t_a" "$t_b" \
      "$tx_a" "$tx_b" "${t_down:-0}" "${t_up:-0}" "$mode" "$t_kill" <<'PY'
import glob, json, os, statistics, sys
run, actors, per_host, hosts = sys.argv[1], int(sys.argv[2]), int(sys.argv[3]), int(sys.argv[4])
t_launch, t_a, t_b = (float(x) * 1e3 for x in sys.argv[5:8])
tx_a, tx_b = int(sys.argv[8]), int(sys.argv[9])
t_down, t_up = float(sys.argv[10]) * 1e3, float(sys.argv[11]) * 1e3
mode = sys.argv[12]
t_kill = float(sys.argv[13]) * 1e3
summ = {}
for f in glob.glob(os.path.join(run, "actors", "actor-*.json")):
    j = json.load(open(f))
    summ[j["worker_id"]] = j
fleet = json.load(open(os.path.join(run, "learner", "fleet.json")))
learner_summary = json.load(open(os.path.join(run, "learner", "summary.json")))
first = [min(a[2] for a in j["weights_arrivals"]) for j in summ.values() if j["weights_arrivals"]]
match_s = (max(first) - t_launch) / 1e3 if first and len(first) == len(summ) else float("nan")
# Per version: arrival at the last actor that got it, against its publish time (versions
# published in the window, when every actor was matched and none cut off).
by_version = {}
for j in summ.values():
    for v, pub, arr in j["weights_arrivals"]:
        d = by_version.setdefault(v, [pub, []])
        d[1].append(arr)
window = {v: d for v, d in by_version.items() if t_a <= d[0] <= t_b}
reach = [max(d[1]) - d[0] for v, d in window.items() if len(d[1]) == len(summ)]
med = lambda xs: statistics.median(xs) if xs else float("nan")
# Bytes per version on the learner's link; one copy of the weights: the final weights file.
weights_bytes = os.path.getsize(os.path.join(run, "learner", "final.safetensors"))
per_version = (tx_b - tx_a) / max(1, len(window))
missing = fleet["reader_missing"]
# Chunks the actors gave up on during the run (not those still unsent when the run stopped).
dropped = sum(j["chunks_dropped"] - j["chunks_dropped_at_stop"] for j in summ.values())
unsent_at_stop = sum(j["chunks_dropped_at_stop"] for j in summ.values())
accepted = fleet["accepted_chunks"]
seconds = learner_summary["seconds"]
# The monitor's actors: distinct worker ids in its status records.
seen = set()
for line in open(os.path.join(run, "monitor.jsonl")):
    r = json.loads(line)
    if r.get("kind") == "status" and r["from"]["role"] == "actor":
        seen.add(r["counters"].get("worker_id"))
# The cut host: the last per_host worker ids; weights after the link came back, and chunks
# (the monitor's agent-steps of those actors after the link-up above those at the link-up).
rejoined_w = rejoined_c = -1
if t_up > 0:
    cut = range(actors - per_host, actors)
    rejoined_w = sum(any(a[2] > t_up for a in summ[w]["weights_arrivals"]) for w in cut if w in summ)
    at_up, last = {}, {}
    for line in open(os.path.join(run, "monitor.jsonl")):
        r = json.loads(line)
        if r.get("kind") != "status" or r["from"]["role"] != "actor": continue
        w = r["counters"].get("worker_id")
        if w not in cut: continue
        steps = r["counters"].get("agent_steps", 0)
        if r["t"] * 1e3 <= t_up: at_up[w] = steps
        last[w] = steps
    rejoined_c = sum(last.get(w, 0) > at_up.get(w, 0) for w in cut)
# The killed relay's host: its other actors (workers 1 .. per_host - 1) turned to the learner
# and had weights again after the kill.
after_kill = -1
if t_kill > 0:
    after_kill = sum(any(a[2] > t_kill for a in summ[w]["weights_arrivals"])
                     for w in range(1, per_host) if w in summ)
out = dict(mode=mode, after_kill=after_kill, actors=actors, hosts=hosts, with_summary=len(summ), match_s=match_s,
           versions_in_window=len(window), reach_median_ms=med(reach),
           reach_max_ms=max(reach) if reach else float("nan"),
           bytes_per_version=per_version, weights_bytes=weights_bytes,
           copies_per_version=per_version / weights_bytes, missing=missing, dropped=dropped, unsent_at_stop=unsent_at_stop,
           accepted=accepted, chunks_per_s=accepted / max(1e-9, seconds), updates=learner_summary.get("version", 0),
           monitor_actors=len(seen), rejoined_weights=rejoined_w, rejoined_chunks=rejoined_c,
           relay_fallbacks=sum(j.get("relay_fallbacks", 0) for j in summ.values()),
           versions_forwarded=sum(j.get("versions_forwarded", 0) for j in summ.values()))
print(json.dumps(out))
PY
)
  echo "$line" > "$run/scale.json"
  summary+=("$line")
  get() { python3 -c "import json,sys; print(json.loads(sys.argv[1])[sys.argv[2]])" "$line" "$1"; }
  expect_summaries=$actors
  [[ $mode == relay ]] && expect_summaries=$((actors - 1))  # the killed relay wrote none
  check "$mode: every actor wrote its summary ($(get with_summary) of $expect_summaries)" "[[ $(get with_summary) -eq $expect_summaries ]]"
  check "$mode: no chunk lost (sequence gaps $(get missing), dropped $(get dropped))" "[[ $(get missing) -eq 0 && $(get dropped) -eq 0 ]]"
  check "$mode: the monitor listed every actor ($(get monitor_actors))" "[[ $(get monitor_actors) -eq $actors ]]"
  check "$mode: versions reached every actor in the window ($(get versions_in_window))" "[[ $(get versions_in_window) -ge 2 ]]"
  if [[ $mode != unicast ]]; then
    check "$mode: the learner sent at most 2 copies per host per version ($(get copies_per_version) copies)" \
      "python3 -c 'import sys; sys.exit(0 if $(get copies_per_version) <= 2 * $hosts else 1)'"
  fi
  if [[ $mode == relay ]]; then
    check "relay: the relays passed versions on ($(get versions_forwarded))" "[[ $(get versions_forwarded) -gt 0 ]]"
    check "relay: only the killed relay's host turned to the learner ($(get relay_fallbacks) of $((per_host - 1)))" \
      "[[ $(get relay_fallbacks) -eq $((per_host - 1)) ]]"
    check "relay: its actors had weights again after the kill ($(get after_kill) of $((per_host - 1)))" \
      "[[ $(get after_kill) -eq $((per_host - 1)) ]]"
  fi
  if [[ $mode == multicast ]]; then
    if [[ $cut_for -gt 0 ]]; then
      check "multicast: the cut-off host's actors got weights again ($(get rejoined_weights) of $per_host)" "[[ $(get rejoined_weights) -eq $per_host ]]"
      check "multicast: the cut-off host's actors sent chunks again ($(get rejoined_chunks) of $per_host)" "[[ $(get rejoined_chunks) -eq $per_host ]]"
    fi
  fi
done
python3 - "${summary[@]}" <<'PY'
import json, sys
rows = [json.loads(a) for a in sys.argv[1:]]
print("| weights by | actors / hosts | all on weights | chunks/s in | lost | version to every actor (median / max) | learner sends per version |")
print("|---|---|---|---|---|---|---|")
for r in rows:
    print(f"| {r['mode']} | {r['actors']} / {r['hosts']} | {r['match_s']:.1f} s | "
          f"{r['chunks_per_s']:.0f} | {r['missing'] + r['dropped']} | "
          f"{r['reach_median_ms']:.0f} / {r['reach_max_ms']:.0f} ms | "
          f"{r['bytes_per_version'] / 1e6:.2f} MB = {r['copies_per_version']:.1f} copies of {r['weights_bytes'] / 1e3:.0f} kB |")
for r in rows:
    print("RESULT " + " ".join(f"{k}={v}" for k, v in r.items()))
PY
[[ $fail -eq 0 ]] && echo "PASSED" || echo "FAILED (logs: runs/netns-scale-$tag-*, kept with --keep)"
exit $fail
