#!/usr/bin/env bash
# End-to-end training throughput of srmt_train (in-process learner + rollout-worker threads) on
# the Bottleneck preset with the paper's batch (16 x 16384 samples per update), in agent-steps/s
# on this machine, and the split of time between environment, inference and learning.
#
#   bench/train_throughput.sh                      # 3 runs of 4x10^6 agent-steps, median
#   bench/train_throughput.sh --runs 1 --steps 2000000 --config deploy/configs/X.yaml
#
# Each run prints srmt_train's own "throughput:" and "time split" lines; the summary gives the
# median over runs and the ratio to the goal (40k agent-steps/s, the paper's 2x10^7 agent-step
# budget in under 10 minutes on 2 CPU cores).
set -euo pipefail
cd "$(dirname "$0")/.."
root="$PWD"
runs=3 steps=4000000 config="$root/deploy/configs/bottleneck-directional-srmt.yaml"
build_dir="$root/build/release" extra=()
while [[ $# -gt 0 ]]; do
  case "$1" in
    --runs) runs="$2"; shift 2 ;;
    --steps) steps="$2"; shift 2 ;;
    --config) config="$2"; shift 2 ;;
    --build-dir) build_dir="$2"; shift 2 ;;
    --set) extra+=(--set "$2"); shift 2 ;;
    -h|--help) sed -n '2,11p' "$0"; exit 0 ;;
    *) echo "train_throughput.sh: unknown argument '$1' (see --help)" >&2; exit 2 ;;
  esac
done
train="$build_dir/learner/trainer/cli/srmt_train"
if [[ ! -x "$train" ]]; then
  cmake --preset release >/dev/null
  cmake --build "$build_dir" -j "$(nproc)" --target srmt_train
fi
echo "config: $config; $runs run(s) of $steps agent-steps; $(nproc) cores: $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs)"
rates=()
for i in $(seq 1 "$runs"); do
  log="$(mktemp)"
  "$train" --config "$config" --no-run-dir --max-env-steps "$steps" "${extra[@]}" > "$log" 2>&1 || {
    cat "$log" >&2; rm -f "$log"; exit 1; }
  grep -E "^throughput|^time split" "$log" | sed "s/^/run $i: /"
  rates+=("$(sed -n 's/^throughput: \([0-9]*\) agent-steps.*/\1/p' "$log")")
  rm -f "$log"
done
printf '%s\n' "${rates[@]}" | sort -n | awk -v n="$runs" '
  { r[NR] = $1 }
  END { m = (n % 2) ? r[(n + 1) / 2] : (r[n / 2] + r[n / 2 + 1]) / 2;
        printf "median: %.0f agent-steps/s over %d run(s) (min %.0f, max %.0f); %.2fx the 40k goal; 2x10^7 agent-steps in %.1f min\n",
               m, n, r[1], r[n], m / 40000, 2e7 / m / 60 }'
