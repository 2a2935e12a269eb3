#!/usr/bin/env bash
# The main job on one machine. Installs missing packages, builds, then runs the environment
# demo: the shortest-path baseline evaluated on the Bottleneck task and on a POGEMA benchmark
# set, printing metric tables (later issues turn this into a local training fleet).
# Usage: deploy/launch-local.sh [--seeds N]
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
cd "$root"
seeds=10
while [[ $# -gt 0 ]]; do
  case "$1" in
    --seeds) seeds="$2"; shift 2 ;;
    -h|--help) sed -n '2,6p' "$0"; exit 0 ;;
    *) echo "launch-local: unknown argument '$1'" >&2; exit 2 ;;
  esac
done

deploy/install-deps.sh
build_dir=${SRMT_BUILD_DIR:-build/release}
cmake -S . -B "$build_dir" -G Ninja -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build "$build_dir" -j "$(nproc)" --target srmt_env

data=$(cd "$root/../shared/data" && pwd)
run_dir="runs/env-demo-$(date +%Y%m%d-%H%M%S)"
mkdir -p "$run_dir"
echo "== shortest-path baseline on Bottleneck (corridor lengths 3..50, 100..1000) =="
"$build_dir/env_server/cli/srmt_env" eval --policy shortest-path --set bottleneck --seeds "$seeds" \
  --csv "$run_dir/bottleneck.csv" --json "$run_dir/bottleneck.json"
echo
echo "== shortest-path baseline on POGEMA benchmark 01-random (MAPF) =="
"$build_dir/env_server/cli/srmt_env" eval --policy shortest-path \
  --set "$data/pogema-benchmark/01-random-mapf.yaml" \
  --csv "$run_dir/random-mapf.csv" --json "$run_dir/random-mapf.json"
echo
echo "results in $run_dir/"
