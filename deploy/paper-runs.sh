#!/usr/bin/env bash
# The paper's Bottleneck runs (Sec. 4.1, Fig. 4): train each (reward, core) config of
# deploy/configs for its full budget (experiment.train_for_env_steps, 2x10^7 agent-steps), then
# evaluate the final weights on the corridor lengths 3..50 and 100..1000 (episode length 2L+100)
# and print one summary table over the runs.
#
#   deploy/paper-runs.sh                          # directional/srmt, then sparse x all 5 cores
#   deploy/paper-runs.sh --rewards sparse --cores "srmt gru"
#   deploy/paper-runs.sh --summary-only           # reprint the table of finished runs
#
# Everything goes to runs/paper/<reward>-<core>/ (train.log, config, metrics.jsonl,
# final.safetensors, eval.csv/json, plots/). A run folder that already has eval.json is skipped
# (delete it to redo the run).
set -euo pipefail
cd "$(dirname "$0")/.."
root="$PWD"

runs=("directional:srmt" "sparse:srmt" "sparse:rmt" "sparse:attention" "sparse:empty" "sparse:gru")
rewards="" cores="" seeds=10 out="$root/runs/paper" build_dir="$root/build/release"
summary_only=0 extra=()
while [[ $# -gt 0 ]]; do
  case "$1" in
    --rewards) rewards="$2"; shift 2 ;;
    --cores) cores="$2"; shift 2 ;;
    --seeds) seeds="$2"; shift 2 ;;
    --out) out="$2"; shift 2 ;;
    --summary-only) summary_only=1; shift ;;
    --set) extra+=(--set "$2"); shift 2 ;;
    -h|--help) sed -n '2,15p' "$0"; exit 0 ;;
    *) echo "paper-runs.sh: unknown argument '$1' (see --help)" >&2; exit 2 ;;
  esac
done
if [[ -n "$rewards" || -n "$cores" ]]; then
  runs=()
  for r in ${rewards:-directional sparse}; do
    for c in ${cores:-srmt rmt attention empty gru}; do runs+=("$r:$c"); done
  done
fi

if [[ $summary_only -eq 0 ]]; then
  "$root/deploy/install-deps.sh"
  cmake --preset release >/dev/null
  cmake --build "$build_dir" -j "$(nproc)" --target srmt_train srmt_eval_cmd
  for rc in "${runs[@]}"; do
    reward="${rc%%:*}" core="${rc##*:}"
    config="$root/deploy/configs/bottleneck-$reward-$core.yaml"
    [[ -f "$config" ]] || { echo "paper-runs.sh: no config $config" >&2; exit 2; }
    dir="$out/$reward-$core"
    if [[ -f "$dir/eval.json" ]]; then echo "== $reward/$core: done before, skipped"; continue; fi
    mkdir -p "$dir"
    echo "== $reward/$core: training ($config)"
    "$build_dir/learner/trainer/srmt_train" --config "$config" --run-dir "$dir" "${extra[@]}" \
      2>&1 | tee "$dir/train.log" | grep --line-buffered -E "^\[|throughput|time split" || true
    [[ -f "$dir/final.safetensors" ]] || { echo "paper-runs.sh: $reward/$core left no weights" >&2; exit 1; }
    echo "== $reward/$core: evaluating on lengths 3..50, 100..1000 ($seeds seeds each)"
    "$build_dir/learner/eval/srmt_eval" --checkpoint "$dir/final.safetensors" --set bottleneck \
      --seeds "$seeds" --csv "$dir/eval.csv" --json "$dir/eval.json.tmp" --plot "$dir/plots" \
      > "$dir/eval.txt"
    mv "$dir/eval.json.tmp" "$dir/eval.json"
  done
fi

python3 - "$out" "${runs[@]}" <<'EOF'
import json, os, re, sys
out, runs = sys.argv[1], sys.argv[2:]
def mean(xs): return sum(xs) / len(xs) if xs else float("nan")
print(f"{'run':<22} {'agent-steps':>11} {'train s':>8} {'steps/s':>8} "
      f"{'CSR 3..30':>10} {'CSR 31..50':>10} {'CSR 100..1000':>13} {'SoC L=1000':>11}")
for rc in runs:
    reward, core = rc.split(":")
    d = os.path.join(out, f"{reward}-{core}")
    try:
        ev = json.load(open(os.path.join(d, "eval.json")))
        summ = json.load(open(os.path.join(d, "summary.json")))
    except OSError:
        print(f"{reward + '/' + core:<22} (not run)")
        continue
    by = {g["x"]: g for g in ev}
    train = [by[x]["csr"] for x in by if 3 <= x <= 30]
    mid = [by[x]["csr"] for x in by if 31 <= x <= 50]
    long = [by[x]["csr"] for x in by if x >= 100]
    soc = by.get(1000, {}).get("soc", float("nan"))
    print(f"{reward + '/' + core:<22} {summ['agent_steps']:>11} {summ['seconds']:>8.0f} "
          f"{summ['agent_steps_per_s']:>8.0f} {mean(train):>10.3f} {mean(mid):>10.3f} "
          f"{mean(long):>13.3f} {soc:>11.1f}")
EOF
