#!/usr/bin/env bash
# Stale and damaged Fast DDS files in /dev/shm, as root in a private mount namespace with a
# tmpfs of its own: a port's mutex of garbage or 0 bytes, a port file of 0 bytes or zero-filled
# (once a SIGABRT, a SIGBUS, or a learner that printed nothing and ignored SIGTERM), and the
# 128 MiB segments SIGKILLed processes leave (three of them once filled a 512 MiB /dev/shm, so
# the next fleet fell back to UDP). Each time a learner and an actor train to their budget and
# exit 0, the leftovers are removed with one message, and a learner ends within a second of
# SIGTERM.
# Usage: stale_shm.sh BUILD_DIR SOURCE_DIR
set -u
B=$(realpath "$1")
S=$(realpath "$2")
source "$(dirname "$0")/mount_namespace.sh"
in_private_mount_namespace "$0" "$@"
logs=$(mktemp -d /tmp/srmt-stale-shm.XXXXXX)
trap 'umount /dev/shm 2>/dev/null; rm -rf "$logs"' EXIT
umount /dev/shm 2>/dev/null
mount -t tmpfs -o size=512m tmpfs /dev/shm || { echo "cannot mount /dev/shm"; exit 1; }
domain=227
p0=$((7410 + 250 * domain))  # participant id 0's ports: p0, p0 + 1
c=(--config "$S/deploy/configs/bottleneck-directional-srmt.yaml"
   --set env.bottleneck_min_length=3 --set env.bottleneck_max_length=8
   --set sampling.batch_size=1024 --set sampling.num_batches_per_epoch=2
   --set sampling.num_workers=1 --experiment stale-shm --domain $domain
   --profile "$S/deploy/profiles/local.xml")
fails=0
fail() { echo "FAIL ($1): $2"; fails=$((fails + 1)); }
fleet() {  # fleet NAME: a learner and an actor to a 20k agent-step budget
  timeout -s KILL 120 "$B/learner/fleet/srmt_learner" "${c[@]}" --max-env-steps 20000 \
    --no-run-dir > "$logs/learner.log" 2>&1 &
  local learner=$!
  timeout -s KILL 120 "$B/actor/process/srmt_actor" "${c[@]}" --worker-id 0 \
    --learner-timeout 30 > "$logs/actor.log" 2>&1
  local actor_rc=$?
  wait "$learner"
  local learner_rc=$?
  if [[ $learner_rc -ne 0 || $actor_rc -ne 0 ]]; then
    fail "$1" "learner exit $learner_rc, actor exit $actor_rc"
    tail -3 "$logs/learner.log" "$logs/actor.log"
    return 1
  fi
  if grep -q "using UDP instead" "$logs/learner.log" "$logs/actor.log"; then
    fail "$1" "fell back to UDP: /dev/shm was full of leftovers"
    return 1
  fi
  return 0
}
sigterm() {  # sigterm NAME: a learner SIGTERMed while it waits for chunks ends within 1 s
  timeout -s KILL 60 "$B/learner/fleet/srmt_learner" "${c[@]}" --max-seconds 40 --no-run-dir \
    > "$logs/term.log" 2>&1 &
  local pid=$!
  sleep 4
  local t0=$(date +%s%N)
  kill -TERM "$pid"
  wait "$pid"
  local rc=$? ms=$(( ($(date +%s%N) - t0) / 1000000 ))
  if [[ $rc -ne 0 || $ms -gt 1000 ]]; then fail "$1" "SIGTERM: exit $rc after $ms ms"; return 1; fi
  echo "   SIGTERM: exit 0 after $ms ms"
}
damage() {  # damage NAME: files of participant id 0's ports, as a crash or a careless user left them
  rm -f /dev/shm/*fastrtps*
  case "$1" in
    mutex-garbage) head -c 32 /dev/urandom > "/dev/shm/sem.fastrtps_port${p0}_mutex"
                   head -c 32 /dev/urandom > "/dev/shm/sem.fastrtps_port$((p0 + 1))_mutex" ;;
    mutex-empty) : > "/dev/shm/sem.fastrtps_port${p0}_mutex"
                 : > "/dev/shm/sem.fastrtps_port$((p0 + 1))_mutex" ;;
    port-empty) : > "/dev/shm/fastrtps_port${p0}"; : > "/dev/shm/fastrtps_port$((p0 + 1))" ;;
    port-zeroed) head -c 1048576 /dev/zero > "/dev/shm/fastrtps_port${p0}"
                 head -c 1048576 /dev/zero > "/dev/shm/fastrtps_port$((p0 + 1))"
                 : > "/dev/shm/fastrtps_port${p0}_el" ;;
  esac
}
for kind in mutex-garbage mutex-empty port-empty port-zeroed; do
  damage "$kind"
  fleet "$kind" && echo "ok: $kind: learner and actor exit 0"
done
# The case that once hung: a learner on zeroed port files, SIGTERMed while it waits for chunks.
damage port-zeroed
sigterm port-zeroed && echo "ok: port-zeroed: SIGTERM"

# Leftovers of SIGKILLed processes: three learners killed, their files an hour old (older than
# the 10 s a file must have to be taken for stale).
rm -f /dev/shm/*fastrtps*
for i in 1 2 3; do
  "$B/learner/fleet/srmt_learner" "${c[@]}" --max-seconds 30 --no-run-dir > /dev/null 2>&1 &
  pid=$!
  sleep 3
  kill -KILL "$pid"
  wait "$pid" 2>/dev/null
done
touch -d '1 hour ago' /dev/shm/*fastrtps*
left=$(du -sm /dev/shm | cut -f1)
echo "   after 3 SIGKILLs: $left MiB in /dev/shm, $(ls /dev/shm | grep -c '^fastrtps_[0-9a-f]*$') segments"
[[ $left -ge 300 ]] || fail sigkill "expected the killed learners' segments (3 x 128 MiB), found $left MiB"
if fleet sigkill; then
  # The learner and the actor start at once: each removes what the other has not yet.
  if grep -q "dead processes left in /dev/shm" "$logs/learner.log" "$logs/actor.log"; then
    echo "ok: sigkill: $(grep -h 'dead processes left' "$logs/learner.log" "$logs/actor.log")"
  else
    fail sigkill "no message about the removed leftovers"
  fi
fi
rest=$(ls /dev/shm | grep -c 'fastrtps' || true)
[[ $rest -eq 0 ]] || { fail sigkill "$rest Fast DDS file(s) left after a clean fleet"; ls -la /dev/shm; }
echo "$fails failure(s)"
[[ $fails -eq 0 ]]
