#!/usr/bin/env bash
# Disk full mid-run (as root: a private mount namespace with a 32 MiB tmpfs as the run folder's
# disk): once a checkpoint exists the disk is filled; the next checkpoint fails, and the run
# must end with a non-zero exit and a message naming the failure and the checkpoint kept, and
# that checkpoint must still resume once space is back.
# Usage: disk_full.sh BUILD_DIR SOURCE_DIR
set -u
B=$(realpath "$1")
S=$(realpath "$2")
source "$(dirname "$0")/mount_namespace.sh"
in_private_mount_namespace "$0" "$@"
disk=$(mktemp -d /tmp/srmt-disk-full.XXXXXX)
logs=$(mktemp -d /tmp/srmt-disk-full-logs.XXXXXX)  # not on the full disk
trap 'umount "$disk" 2>/dev/null; rm -rf "$disk" "$logs"' EXIT
mount -t tmpfs -o size=32m tmpfs "$disk" || { echo "cannot mount a tmpfs"; exit 1; }
run=$disk/run
T=$B/learner/trainer/cli/srmt_train
args=(--config "$S/deploy/configs/bottleneck-directional-srmt.yaml"
      --set env.bottleneck_min_length=3 --set env.bottleneck_max_length=8
      --set sampling.batch_size=1024 --set sampling.num_batches_per_epoch=2
      --set experiment.save_every_sec=1)
"$T" "${args[@]}" --max-env-steps 100000000 --max-seconds 120 --run-dir "$run" > "$logs/log" 2>&1 &
pid=$!
for _ in $(seq 1 600); do
  compgen -G "$run/checkpoints/ckpt-*" > /dev/null && break
  sleep 0.1
done
first=$(ls -d "$run"/checkpoints/ckpt-* 2>/dev/null | head -1)
if [[ -z "$first" ]]; then echo "FAIL: no first checkpoint"; kill "$pid"; cat "$logs/log"; exit 1; fi
# Fill the disk (dd stops at ENOSPC).
dd if=/dev/zero of="$disk/filler" bs=1M > /dev/null 2>&1
start=$(date +%s)
wait "$pid"
rc=$?
took=$(( $(date +%s) - start ))
fails=0
out=$(cat "$logs/log")
if [[ $rc -eq 0 || $rc -ge 128 ]]; then echo "FAIL: exit $rc after the disk filled"; fails=$((fails + 1)); fi
if (( took > 60 )); then echo "FAIL: ran $took s on a full disk"; fails=$((fails + 1)); fi
for want in "failed" "training stops" "is kept: resume from it"; do
  if [[ "$out" != *"$want"* ]]; then echo "FAIL: no '$want' in the output"; fails=$((fails + 1)); fi
done
echo "exit $rc after $took s: $(grep -m1 "training stops" "$logs/log")"
kept=$(ls -d "$run"/checkpoints/ckpt-* | tail -1)
rm -f "$disk/filler"
# The kept checkpoint resumes (space is back).
"$T" "${args[@]}" --max-env-steps 100000000 --max-seconds 5 --resume "$run" \
  > "$logs/resume.log" 2>&1
rc=$?
if [[ $rc -ne 0 ]] || ! grep -q "resum" "$logs/resume.log"; then
  echo "FAIL: resuming $kept: exit $rc"; tail -5 "$logs/resume.log"; fails=$((fails + 1))
else
  echo "resumed from $kept: $(grep -m1 -i "resum" "$logs/resume.log")"
fi
echo "$fails failure(s)"
[[ $fails -eq 0 ]]
