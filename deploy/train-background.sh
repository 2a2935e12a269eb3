#!/usr/bin/env bash
# Trains in the background at low priority and resumes after an interruption: the first call
# starts the run in RUN_DIR, later calls continue it from its newest verified checkpoint.
# Usage: deploy/train-background.sh CONFIG RUN_DIR [srmt_train args...]
#   e.g. deploy/train-background.sh deploy/configs/lifelong-mazes-lite.yaml runs/lmapf-lite
# The log is RUN_DIR/train.log; the program is copied to RUN_DIR/bin so that rebuilding the
# tree does not change a running training.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
if [[ $# -lt 2 ]]; then
  echo "usage: $0 CONFIG RUN_DIR [srmt_train args...]" >&2
  exit 2
fi
config=$1 run=$2
shift 2
build=${SRMT_BUILD_DIR:-$root/build/release}
if [[ ! -x "$build/learner/trainer/srmt_train" ]]; then
  SRMT_WITH_REFERENCE=0 "$root/deploy/install-deps.sh"
  cmake -S "$root" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release
  cmake --build "$build" --target srmt_train
fi
mkdir -p "$run/bin"
if [[ ! -x "$run/bin/srmt_train" ]]; then cp "$build/learner/trainer/srmt_train" "$run/bin/"; fi
if compgen -G "$run/checkpoints/ckpt-*" > /dev/null; then
  args=(--resume "$run")
  echo "resuming $run"
else
  args=(--config "$config" --run-dir "$run")
  echo "starting $run"
fi
nohup nice -n 19 "$run/bin/srmt_train" "${args[@]}" "$@" >> "$run/train.log" 2>&1 &
echo "pid $! (log $run/train.log)"
