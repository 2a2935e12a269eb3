#!/usr/bin/env bash
# A small /dev/shm (Docker's default is 64 MiB), as root in a private mount namespace: a fleet
# of a learner and an actor still trains to its budget and both exit 0, over UDP when the
# shared-memory transport's segment does not fit, on the CDR path when zero-copy pools do not;
# each process says so once, and nothing dies of SIGBUS (it once did, silently, at start).
# Usage: small_shm.sh BUILD_DIR SOURCE_DIR
set -u
B=$(realpath "$1")
S=$(realpath "$2")
source "$(dirname "$0")/mount_namespace.sh"
in_private_mount_namespace "$0" "$@"
logs=$(mktemp -d /tmp/srmt-small-shm.XXXXXX)
trap 'umount /dev/shm 2>/dev/null; rm -rf "$logs"' EXIT
fails=0
run_fleet() {  # run_fleet SHM_SIZE PROFILE WANT
  local size=$1 profile=$2 want=$3
  umount /dev/shm 2>/dev/null
  mount -t tmpfs -o "size=$size" tmpfs /dev/shm || { echo "cannot mount /dev/shm"; exit 1; }
  local c=(--config "$S/deploy/configs/bottleneck-directional-srmt.yaml"
           --set env.bottleneck_min_length=3 --set env.bottleneck_max_length=8
           --set sampling.batch_size=1024 --set sampling.num_batches_per_epoch=2
           --set sampling.num_workers=1 --experiment small-shm --domain 229
           --profile "$S/deploy/profiles/$profile")
  timeout 120 "$B/learner/fleet/srmt_learner" "${c[@]}" --max-env-steps 20000 --no-run-dir \
    > "$logs/learner.log" 2>&1 &
  local learner=$!
  timeout 120 "$B/actor/process/srmt_actor" "${c[@]}" --worker-id 0 --learner-timeout 30 \
    > "$logs/actor.log" 2>&1
  local actor_rc=$?
  wait "$learner"
  local learner_rc=$?
  if [[ $learner_rc -ne 0 || $actor_rc -ne 0 ]]; then
    echo "FAIL ($size, $profile): learner exit $learner_rc, actor exit $actor_rc"
    tail -3 "$logs/learner.log" "$logs/actor.log"; fails=$((fails + 1)); return
  fi
  for f in learner actor; do
    if ! grep -q "$want" "$logs/$f.log"; then
      echo "FAIL ($size, $profile): the $f did not say '$want'"; fails=$((fails + 1))
    fi
  done
  echo "ok: /dev/shm $size, $profile: both exit 0; $(grep -m1 "$want" "$logs/learner.log" | cut -c1-150)"
}
run_fleet 64m local.xml "using UDP instead, without zero-copy"
run_fleet 300m local-zero-copy.xml "weights and chunks go the CDR path"
# local.xml has no zero-copy profiles: nothing to say about them on a mid-sized /dev/shm.
run_fleet 300m local.xml "trajectory chunks: CDR path"
if grep -q "zero-copy pools" "$logs/learner.log" "$logs/actor.log"; then
  echo "FAIL: a zero-copy warning with local.xml"; fails=$((fails + 1))
fi
echo "$fails failure(s)"
[[ $fails -eq 0 ]]
