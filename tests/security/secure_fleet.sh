#!/usr/bin/env bash
# DDS Security on one host (UDP loopback, deploy/profiles/secure.xml, certificates from
# deploy/security/make-certs.sh in a temporary folder):
#  1. a secure learner + actor train (weights versions advance) and a secure monitor sees them;
#  2. a participant with a certificate from an untrusted CA, and one without security at all,
#     receive no weights and cannot inject trajectories (the injector never matches the
#     learner; the learner accepts chunks from worker 0 only);
#  3. the actor's certificate cannot publish weights (access control refuses the writer).
# Usage: tests/security/secure_fleet.sh BUILD_DIR
set -euo pipefail
root=$(cd "$(dirname "$0")/../.." && pwd)
build=$(cd "${1:?build dir}" && pwd)
learner_bin=$build/learner/fleet/srmt_learner
actor_bin=$build/actor/process/srmt_actor
monitor_bin=$build/learner/monitor/srmt_monitor
peer=$build/tests/transport/transport_peer
injector=$build/tests/fleet/fleet_injector
for b in "$learner_bin" "$actor_bin" "$monitor_bin" "$peer" "$injector"; do
  [[ -x "$b" ]] || { echo "secure_fleet: missing $b (build it first)"; exit 1; }
done
lib=$(ldconfig -p | awk '/libfastrtps.so.2.9 /{p = $NF} END {print p}')
[[ $(strings "$lib" | grep -c builtin.PKI-DH) -gt 0 ]] ||
  { echo "SKIPPED: this Fast DDS ($lib) has no security plugins"; exit 77; }
work=$(mktemp -d /tmp/srmt_secure_XXXXXX)
pids=()
cleanup() {
  for p in "${pids[@]}"; do kill -9 "$p" 2> /dev/null || true; done
  wait 2> /dev/null || true
  [[ ${KEEP:-0} == 1 ]] || rm -rf "$work"
}
trap cleanup EXIT
"$root/deploy/security/make-certs.sh" "$work/certs" --intruder > /dev/null
profile() {  # profile NAME [CERT [DIR]]: secure.xml with CERT's certificate and key from DIR
  local name=$1 cert=${2:-$1} dir=${3:-$work/certs}
  sed -e "s|@SECURITY_DIR@|$dir|g" -e "s|@ROLE@|$cert|g" "$root/deploy/profiles/secure.xml" \
    > "$work/$name.xml"
  echo "$work/$name.xml"
}
domain=$((150 + $$ % 80))
common=(--config "$root/deploy/configs/bottleneck-directional-srmt.yaml"
        --set env.bottleneck_min_length=3 --set env.bottleneck_max_length=8
        --set sampling.batch_size=1024 --set sampling.num_batches_per_epoch=2
        --set sampling.num_workers=1 --set sampling.num_envs_per_worker=16
        --experiment secure-test --domain "$domain")
fail=0
check() { if eval "$2"; then echo "ok: $1"; else echo "FAIL: $1"; fail=1; fi; }
version() { sed -n 's/.*version=\([0-9]*\).*/\1/p' "$work/learner.log" | tail -1; }

"$learner_bin" "${common[@]}" --profile "$(profile learner)" --max-seconds 90 \
  --run-dir "$work/learner" --progress-every 1 > "$work/learner.log" 2>&1 &
pids+=($!)
learner_pid=$!
"$actor_bin" "${common[@]}" --profile "$(profile actor)" --worker-id 0 --learner-timeout 60 \
  > "$work/actor.log" 2>&1 &
pids+=($!)
for _ in $(seq 1 60); do [[ "$(version)" -ge 3 ]] 2> /dev/null && break; sleep 1; done
check "a secure learner + actor train (weights v$(version))" '[[ "$(version)" -ge 3 ]]'
# 10 s: a secure participant's discovery includes the authentication handshakes; 4 s missed
# the actor once in a clean run on the loaded 2-core machine (the learner was seen).
"$monitor_bin" --domain "$domain" --profile "$(profile monitor)" --experiment secure-test --once \
  --json --once-wait 10 > "$work/monitor.log" 2>&1 || true
check "a secure monitor sees the learner and the worker" \
  'grep -q "\"role\":\"actor\"" "$work/monitor.log" && grep -q "\"role\":\"learner\"" "$work/monitor.log"'

# 2. Outsiders: a complete security setup under an untrusted CA; no security at all (the
#    local profile).
intruder=$(profile intruder intruder "$work/certs/intruder")
"$peer" weights-reader --domain "$domain" --profiles "$intruder" --floats 1 --timeout-ms 6000 \
  > "$work/intruder-weights.log" 2>&1 && rc=0 || rc=$?
check "an untrusted certificate receives no weights (rc $rc: $(tail -1 "$work/intruder-weights.log" | cut -c1-80))" \
  '[[ $rc -ne 0 ]] && ! grep -q "newest_version=" "$work/intruder-weights.log"'
"$peer" weights-reader --domain "$domain" --profiles "$root/deploy/profiles/local.xml" --floats 1 \
  --timeout-ms 6000 > "$work/plain-weights.log" 2>&1 && rc=0 || rc=$?
check "a participant without security receives no weights (rc $rc)" \
  '[[ $rc -ne 0 ]] && ! grep -q "newest_version=" "$work/plain-weights.log"'
accepted_before=$(sed -n 's/.*accepted=\([0-9]*\).*/\1/p' "$work/learner.log" | tail -1)
"$injector" --profile "$intruder" --domain "$domain" --experiment secure-test --count 2 \
  > "$work/intruder-inject.log" 2>&1 && rc=0 || rc=$?
check "an untrusted certificate cannot inject trajectories ($(tail -1 "$work/intruder-inject.log" | cut -c1-60))" \
  '[[ $rc -ne 0 ]] && grep -q "no learner matched" "$work/intruder-inject.log"'
"$injector" --profile "$root/deploy/profiles/local.xml" --domain "$domain" \
  --experiment secure-test --count 2 > "$work/plain-inject.log" 2>&1 && rc=0 || rc=$?
check "a participant without security cannot inject trajectories" \
  '[[ $rc -ne 0 ]] && grep -q "no learner matched" "$work/plain-inject.log"'

# 3. The actor's certificate may not publish weights.
"$peer" weights-writer --domain "$domain" --profiles "$(profile actor-as-learner actor)" \
  --floats 1000 --versions 1 --wait-readers 1 --timeout-ms 5000 > "$work/actor-weights.log" 2>&1 &&
  rc=0 || rc=$?
check "the actor's certificate cannot publish weights (rc $rc: $(grep -m1 -o 'error=.*' "$work/actor-weights.log" | cut -c1-90))" \
  '[[ $rc -ne 0 ]] && ! grep -q "published_all=1" "$work/actor-weights.log"'

kill -TERM "$learner_pid"
for _ in $(seq 1 30); do kill -0 "$learner_pid" 2> /dev/null || break; sleep 1; done
done_line=$(grep -h "learner done" "$work/learner.log" || true)
echo "learner: $done_line"
check "the learner refused nothing and only worker 0 sent chunks" \
  'python3 -c "import json,sys; f=json.load(open(\"$work/learner/fleet.json\")); sys.exit(0 if f[\"rejected_chunks\"]==0 and list(f[\"workers\"])==[\"0\"] else 1)"'
[[ $fail -eq 0 ]] && echo PASSED || { echo "FAILED (KEEP=1 keeps $work)"; for f in "$work"/*.log; do echo "== $f"; tail -n 5 "$f"; done; }
exit $fail
