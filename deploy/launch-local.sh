#!/usr/bin/env bash
# The main job on one machine: installs missing packages, builds, trains SRMT on the Bottleneck
# task in one process (learner + actor threads; the DDS fleet comes with the transport work),
# then evaluates the trained policy and the shortest-path baseline on the paper's test lengths
# (3..50, 100..1000) and prints the tables. Everything lands in runs/<name>/.
# Usage: deploy/launch-local.sh [--name NAME] [--max-env-steps N] [--seeds N] [--paper]
#   default: corridors 3..8, directional reward, SRMT core, 1.2M agent-steps (about 30 s here)
#   --paper: the paper's setup (corridors 3..30, Table 1 batch), 2x10^7 agent-steps by default
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
cd "$root"
name="bottleneck-$(date +%Y%m%d-%H%M%S)"
steps=""
seeds=10
paper=0
while [[ $# -gt 0 ]]; do
  case "$1" in
    --name) name="$2"; shift 2 ;;
    --max-env-steps) steps="$2"; shift 2 ;;
    --seeds) seeds="$2"; shift 2 ;;
    --paper) paper=1; shift ;;
    -h|--help) sed -n '2,9p' "$0"; exit 0 ;;
    *) echo "launch-local: unknown argument '$1'" >&2; exit 2 ;;
  esac
done

deploy/install-deps.sh
build_dir=${SRMT_BUILD_DIR:-build/release}
cmake -S . -B "$build_dir" -G Ninja -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build "$build_dir" -j "$(nproc)" --target srmt_env srmt_train srmt_eval_cmd

run_dir="runs/$name"
mkdir -p "$run_dir"
config=deploy/configs/bottleneck-directional-srmt.yaml
if [[ $paper -eq 1 ]]; then
  overrides=()
  steps=${steps:-20000000}
else
  # The short setup the `learning` test checks: it reaches CSR 1.0 in well under a minute.
  overrides=(--set env.bottleneck_min_length=3 --set env.bottleneck_max_length=8
             --set sampling.batch_size=2048 --set sampling.num_batches_per_epoch=4
             --set sampling.num_workers=2 --set sampling.num_envs_per_worker=32
             --set sampling.shuffle_minibatches=true --set experiment.seed=1)
  steps=${steps:-1200000}
fi

echo "== training: $config ${overrides[*]} for $steps agent-steps =="
"$build_dir/learner/trainer/srmt_train" --config "$config" "${overrides[@]}" \
  --max-env-steps "$steps" --run-dir "$run_dir/train"
echo
echo "== trained SRMT policy on the Bottleneck test lengths ($seeds seeds each) =="
"$build_dir/learner/eval/srmt_eval" --checkpoint "$run_dir/train/final.safetensors" \
  --set bottleneck --seeds "$seeds" --csv "$run_dir/eval.csv" --json "$run_dir/eval.json" \
  --plot "$run_dir/plots"
echo
echo "== shortest-path baseline on the same lengths =="
"$build_dir/learner/eval/srmt_eval" --policy shortest-path --set bottleneck --seeds "$seeds" \
  --csv "$run_dir/baseline.csv" --json "$run_dir/baseline.json"
echo
echo "results in $run_dir/ (train/ holds config.yaml, metrics.jsonl, final.safetensors)"
