#!/usr/bin/env bash
# Training in the background at low priority, resumable, in two stages:
#   1. behaviour cloning of PIBT (srmt_bc) into RUN_DIR/bc.safetensors (skipped when present);
#   2. PPO from those weights (srmt_train --init-weights), continued from its newest checkpoint
#      when RUN_DIR already has one.
# Usage: deploy/train-lmapf.sh CONFIG RUN_DIR [BC_STEPS [PPO_STEPS]]
#   e.g. deploy/train-lmapf.sh deploy/configs/lifelong-mazes-lite.yaml runs/lmapf-lite-bc
#   BC_STEPS 0: no cloning, PPO from the reference initialisation (any config, Bottleneck too).
# Logs: RUN_DIR/bc.log, RUN_DIR/train.log. Programs are copied to RUN_DIR/bin first.
# Environment: SRMT_SET="key=value ..." config overrides for both stages (e.g.
# "env.num_agents=256"); SRMT_BC_INIT=W.safetensors starts the cloning from earlier weights.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
if [[ $# -lt 2 ]]; then
  echo "usage: $0 CONFIG RUN_DIR [BC_STEPS [PPO_STEPS]]" >&2
  exit 2
fi
# Absolute, since the stages run from the repository root.
config=$(realpath "$1") run=$(mkdir -p "$2" && cd "$2" && pwd) bc_steps=${3:-4000000} ppo_steps=${4:-}
build=${SRMT_BUILD_DIR:-$root/build/release}
if [[ ! -x "$build/learner/trainer/srmt_bc" || ! -x "$build/learner/trainer/cli/srmt_train" ]]; then
  SRMT_WITH_REFERENCE=0 "$root/deploy/install-deps.sh"
  cmake -S "$root" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release
  cmake --build "$build" --target srmt_bc srmt_train
fi
sets=()
for kv in ${SRMT_SET:-}; do sets+=(--set "$kv"); done
init=()
[[ -n "${SRMT_BC_INIT:-}" ]] && init=(--init-weights "$SRMT_BC_INIT")
mkdir -p "$run/bin"
for p in learner/trainer/srmt_bc learner/trainer/cli/srmt_train; do
  [[ -x "$run/bin/${p##*/}" ]] || cp "$build/$p" "$run/bin/"
done
(
  cd "$root"
  warm=(--init-weights "$run/bc.safetensors")
  if [[ "$bc_steps" == 0 ]]; then
    warm=()
  elif [[ ! -f "$run/bc.safetensors" ]]; then
    nice -n 19 "$run/bin/srmt_bc" --config "$config" "${sets[@]}" "${init[@]}" --expert pibt \
      --max-env-steps "$bc_steps" --rollout 8 --out "$run/bc.safetensors" >> "$run/bc.log" 2>&1
  fi
  budget=()
  [[ -n "$ppo_steps" ]] && budget=(--max-env-steps "$ppo_steps")
  if compgen -G "$run/checkpoints/ckpt-*" > /dev/null; then
    nice -n 19 "$run/bin/srmt_train" --resume "$run" "${budget[@]}" --checkpoint-every-s 120 \
      >> "$run/train.log" 2>&1
  else
    nice -n 19 "$run/bin/srmt_train" --config "$config" "${sets[@]}" --run-dir "$run" \
      "${warm[@]}" "${budget[@]}" --checkpoint-every-s 120 \
      >> "$run/train.log" 2>&1
  fi
) &
echo "pid $! (logs $run/bc.log, $run/train.log)"
