#!/usr/bin/env bash
# Careless command lines: every bad budget, count or config path is refused with a non-zero exit
# and a message that names the flag (none means "no budget" or "the default" silently).
# Usage: bad_flags.sh BUILD_DIR SOURCE_DIR
set -u
B=$1
S=$2
C=$S/deploy/configs/bottleneck-directional-srmt.yaml
fails=0
expect() {  # expect "<substring>" program args...
  local want=$1
  shift
  local out rc
  out=$("$@" 2>&1)
  rc=$?
  if [[ $rc -eq 0 || $rc -ge 128 ]] || [[ "$out" != *"$want"* ]]; then
    echo "FAIL ($rc): $* -> $(echo "$out" | head -3)"
    fails=$((fails + 1))
  else
    echo "ok: ${*:2} -> $(echo "$out" | grep -m1 -F -- "$want")"
  fi
}
T=$B/learner/trainer/cli/srmt_train
L=$B/learner/fleet/srmt_learner
A=$B/actor/process/srmt_actor
E=$B/actor/eval/srmt_eval
expect "is actually a directory" "$T" --config /tmp --max-env-steps 10
expect "--actors" "$T" --config "$C" --actors 0
expect "--actors" "$T" --config "$C" --actors -3
expect "--max-env-steps" "$T" --config "$C" --max-env-steps 0
expect "did you mean --max-env-steps (for --max-env-step)?" "$T" --config "$C" --max-env-step 1000
expect "did you mean --checkpoint (for --chekpoint)?" "$E" --chekpoint x.safetensors
expect "--max-env-steps" "$T" --config "$C" --max-env-steps -5
expect "--max-seconds: must be a finite number > 0, got nan" "$T" --config "$C" --max-seconds nan
expect "--max-seconds" "$T" --config "$C" --max-seconds -1
expect "--max-seconds" "$T" --config "$C" --max-seconds 0
expect "--max-env-steps" "$L" --config "$C" --max-env-steps 0
expect "--max-seconds" "$L" --config "$C" --max-seconds nan
expect "--envs: Value 100000000 not in range 1 to 65536" "$A" --config "$C" --worker-id 0 --envs 100000000
expect "--max-seconds" "$A" --config "$C" --worker-id 0 --max-seconds -1
expect "--lengths: Value 1000000000 not in range" "$E" --policy shortest-path --lengths 1000000000
expect "--lengths picks Bottleneck corridor lengths; it has no meaning with --set 02-mazes-lmapf" \
  "$E" --policy pibt --set 02-mazes-lmapf --lengths 5 --limit 1
expect "--scenario excludes --bottleneck" "$B/env_server/cli/srmt_env" render \
  --scenario "$S/tests/assets/replay/bad/duplicate_key.json" --bottleneck 5 --out /dev/null
expect "sampling.num_envs_per_worker: must be in [1, 65536]" "$T" --config "$C" \
  --set sampling.num_envs_per_worker=100000000 --max-env-steps 10
expect "env.bottleneck_max_length: must be in [1, 100000]" "$T" --config "$C" \
  --set env.bottleneck_max_length=1000000000 --max-env-steps 10
expect "no fleet process heard on DDS domain 232" "$B/learner/monitor/srmt_monitor" --once \
  --once-wait 1 --domain 232 --profile "$S/deploy/profiles/local.xml"
# (domains 231 and 232: outside the 1..230 that the transport, fleet and monitor tests draw from)
# An agent pointed at an env server that does not exist ends with an error after its idle
# bound (it used to wait forever).
start=$(date +%s)
expect "no observations from env server 'nobody'" "$B/actor/agent/srmt_agent" \
  --weights "$S/data/weights/srmt-lmapf-lite-bc/weights.safetensors" --env-server nobody \
  --agent-id 0 --domain 231 --profiles "$S/deploy/profiles/local.xml" --idle-exit-s 2
if (( $(date +%s) - start > 20 )); then echo "FAIL: the agent took $(( $(date +%s) - start )) s"; fails=$((fails + 1)); fi
# A FIFO where a file is expected used to block open() (the program then ignored SIGTERM), and
# /dev/zero as a map list was read until memory ran out: refused at once by name.
fifo=$(mktemp -u /tmp/srmt-fifo.XXXXXX)
mkfifo "$fifo"
expect "config file '$fifo' is a FIFO (named pipe), not a regular file" timeout 20 "$T" \
  --config "$fifo" --max-env-steps 10
expect "safetensors file '$fifo' is a FIFO (named pipe), not a regular file" timeout 20 "$E" \
  --checkpoint "$fifo" --set bottleneck
expect "safetensors file '$fifo' is a FIFO (named pipe), not a regular file" timeout 20 \
  "$B/actor/agent/srmt_agent" --weights "$fifo" --env-server nobody --agent-id 0 --domain 231 \
  --profiles "$S/deploy/profiles/local.xml" --idle-exit-s 2
expect "'/dev/zero' is a character device, not a regular file" timeout 20 "$T" --config "$C" \
  --set env.map_source=map_list --set env.map_list=/dev/zero --max-env-steps 10
expect "input file '$fifo' is a FIFO (named pipe), not a regular file" timeout 20 \
  "$B/env_server/cli/srmt_env" replay --scenario "$fifo"
rm -f "$fifo"
# Experiment names go into run folder names: "../escape" once wrote outside runs/.
expect "experiment.name: may use only A-Z a-z 0-9 . _ - (it names run folders), got '/'" "$T" \
  --config "$C" --set experiment.name=../escape --max-env-steps 10
expect "experiment name: may use only A-Z a-z 0-9 . _ - (it names run folders), got '/'" "$L" \
  --config "$C" --experiment ../escape --max-env-steps 10 --domain 232 \
  --profile "$S/deploy/profiles/local.xml"
expect "--experiment: must not start with '.', got '.hidden'" "$A" --config "$C" \
  --experiment .hidden --worker-id 0 --domain 232 --profile "$S/deploy/profiles/local.xml"
if [[ -e "$(dirname "$PWD")/escape" ]] || compgen -G "$PWD/escape-*" > /dev/null; then
  echo "FAIL: a run folder escaped runs/"; fails=$((fails + 1))
fi
# A fleet's multicast group that is none, or a port out of range: refused before anything
# starts or any run folder is made.
hosts=$(mktemp)
printf 'localhost learner 1 0\nlocalhost actor 1 1\n' > "$hosts"
expect "--weights-multicast: '10.1.2.3' is not an IPv4 multicast group" \
  "$S/deploy/launch-fleet.sh" "$hosts" --name bad-multicast --weights-multicast 10.1.2.3
expect "--weights-multicast: '239.1.2' is not an IPv4 multicast group" \
  "$S/deploy/launch-fleet.sh" "$hosts" --name bad-multicast --weights-multicast 239.1.2
expect "--weights-multicast: port must be 1..65535, not '70000'" \
  "$S/deploy/launch-fleet.sh" "$hosts" --name bad-multicast --weights-multicast 239.1.2.3:70000
expect "--weights-relay and --weights-multicast: choose one" \
  "$S/deploy/launch-fleet.sh" "$hosts" --name bad-multicast --weights-relay --weights-multicast 239.1.2.3
expect "--weights-relay forward needs --relay-domain" "$A" --config "$C" --worker-id 0 --weights-relay forward
expect "--weights-relay: relay not in {none,forward,follow}" "$A" --config "$C" --worker-id 0 --weights-relay relay
rm -f "$hosts"
if [[ -e "$S/runs/bad-multicast" ]]; then
  echo "FAIL: a refused --weights-multicast left runs/bad-multicast"; fails=$((fails + 1))
fi
# An actor whose model the learner's weights do not fit (another core) exits 3 within its
# --max-seconds, naming the refusal (it once waited past its budget and exited 0).
"$L" --config "$C" --set sampling.num_workers=1 --experiment refusal --domain 232 \
  --profile "$S/deploy/profiles/local.xml" --max-env-steps 100000000 --max-seconds 60 \
  --no-run-dir > /dev/null 2>&1 &
learner=$!
start=$(date +%s)
expect "no weights it could run were received (weights version 0 refused: another model: core" \
  timeout 40 "$A" --config "$C" --set sampling.num_workers=1 --set model.core=rmt \
  --experiment refusal --worker-id 0 --domain 232 --profile "$S/deploy/profiles/local.xml" \
  --max-seconds 6
took=$(( $(date +%s) - start ))
if (( took > 20 )); then echo "FAIL: the refused actor took $took s (--max-seconds 6)"; fails=$((fails + 1)); fi
kill -INT "$learner" 2>/dev/null
wait "$learner" 2>/dev/null
echo "$fails failure(s)"
[[ $fails -eq 0 ]]
