#!/usr/bin/env bash
# End-to-end training throughput of srmt_train (in-process learner + rollout-worker threads), in
# agent-steps/s on this machine, with the split of time between environment, inference,
# learning and waiting for weights. Default: the Bottleneck preset with the paper's batch
# (16 x 16384 samples per update).
#
#   bench/train_throughput.sh                      # 3 runs of 4x10^6 agent-steps, median
#   bench/train_throughput.sh --runs 1 --steps 2000000 --config deploy/configs/X.yaml
#   bench/train_throughput.sh --config C --arm before /tmp/old/build/release "--threads 2" \
#                                         --arm after build/release ""
#
# Each --arm LABEL BUILD_DIR ARGS is one srmt_train (BUILD_DIR's) with extra ARGS (a --config
# among them replaces the common one, for an older tree's copy of a config); with arms,
# run i of every arm goes before run i+1 of any (paired, so drift hits all arms alike) and the
# summary gives each arm's median and its ratio to the first arm's. Without arms: this build.
# The summary's goal ratio is against 40k agent-steps/s (the paper's 2x10^7 agent-step budget
# in under 10 minutes on 2 CPU cores).
set -euo pipefail
cd "$(dirname "$0")/.."
root="$PWD"
runs=3 steps=4000000 config="$root/deploy/configs/bottleneck-directional-srmt.yaml"
build_dir="$root/build/release" extra=() labels=() builds=() arm_args=()
while [[ $# -gt 0 ]]; do
  case "$1" in
    --runs) runs="$2"; shift 2 ;;
    --steps) steps="$2"; shift 2 ;;
    --config) config="$2"; shift 2 ;;
    --build-dir) build_dir="$2"; shift 2 ;;
    --set) extra+=(--set "$2"); shift 2 ;;
    --arm)
      [[ $# -ge 4 ]] || { echo "train_throughput.sh: --arm needs LABEL BUILD_DIR ARGS" >&2; exit 2; }
      labels+=("$2"); builds+=("$3"); arm_args+=("$4"); shift 4 ;;
    -h|--help) sed -n '2,17p' "$0"; exit 0 ;;
    *) echo "train_throughput.sh: unknown argument '$1' (see --help)" >&2; exit 2 ;;
  esac
done
if [[ ${#labels[@]} -eq 0 ]]; then labels=(this); builds=("$build_dir"); arm_args=(""); fi
for i in "${!labels[@]}"; do
  train="${builds[$i]}/learner/trainer/cli/srmt_train"
  if [[ ! -x "$train" ]]; then
    if [[ "${builds[$i]}" == "$root/build/release" || "${builds[$i]}" == "build/release" ]]; then
      cmake --preset release >/dev/null
      cmake --build "$root/build/release" -j "$(nproc)" --target srmt_train
    else
      echo "train_throughput.sh: arm '${labels[$i]}': no srmt_train in ${builds[$i]}" >&2; exit 2
    fi
  fi
done
echo "config: $config; $runs run(s) of $steps agent-steps per arm; $(nproc) cores: $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs)"
declare -A rates
for r in $(seq 1 "$runs"); do
  for i in "${!labels[@]}"; do
    log="$(mktemp)"
    read -r -a args <<< "${arm_args[$i]}"
    cfg=(--config "$config")  # an arm's own --config (an older tree's copy) replaces it
    [[ " ${arm_args[$i]} " == *" --config "* ]] && cfg=()
    "${builds[$i]}/learner/trainer/cli/srmt_train" "${cfg[@]}" --no-run-dir \
      --max-env-steps "$steps" "${extra[@]}" "${args[@]}" > "$log" 2>&1 || {
      cat "$log" >&2; rm -f "$log"; exit 1; }
    grep -E "^throughput|^time split" "$log" | sed "s/^/${labels[$i]} run $r: /"
    rates[$i]+="$(sed -n 's/^throughput: \([0-9]*\) agent-steps.*/\1/p' "$log") "
    rm -f "$log"
  done
done
median() { printf '%s\n' $1 | sort -n | awk '{ r[NR] = $1 } END { print (NR % 2) ? r[(NR + 1) / 2] : (r[NR / 2] + r[NR / 2 + 1]) / 2 }'; }
first="$(median "${rates[0]}")"
for i in "${!labels[@]}"; do
  m="$(median "${rates[$i]}")"
  printf '%s\n' ${rates[$i]} | sort -n | awk -v n="$runs" -v m="$m" -v f="$first" -v l="${labels[$i]}" \
      -v a="${arm_args[$i]}" -v b="${builds[$i]}" '
    { r[NR] = $1 }
    END { printf "%s (%s, %s): median %.0f agent-steps/s over %d run(s) (min %.0f, max %.0f); %.2fx the first arm; %.2fx the 40k goal; 2x10^7 agent-steps in %.1f min\n",
                 l, b, (a == "" ? "no extra flags" : a), m, n, r[1], r[n], m / f, m / 40000, 2e7 / m / 60 }'
done
