#!/usr/bin/env bash
# Two builds side by side in one run (e.g. before and after a refactor): environment
# (srmt_env bench, every scenario, 1 thread), model (srmt_model bench, Bottleneck preset:
# inference and training) and end-to-end training (srmt_train, Bottleneck directional SRMT,
# 10^6 agent-steps) throughput. Each round measures every figure of both builds back to back,
# alternating which goes first, and pauses after training runs; the summary gives each figure's
# median over rounds for both builds, the ratio new / old, and every round's value.
#
#   bench/side_by_side.sh --old OLD_BUILD_DIR --new NEW_BUILD_DIR [--rounds 3] [--steps 1000000]
#
# An old build: `git worktree add /tmp/old <commit> && cmake -S /tmp/old -B /tmp/old/build -G
# Ninja -DCMAKE_BUILD_TYPE=Release && ninja -C /tmp/old/build srmt_env srmt_model srmt_train`
# (the model's target was srmt_model_cmd before commit a96080a).
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
old="" new="" rounds=3 steps=1000000
while [[ $# -gt 0 ]]; do
  case "$1" in
    --old) old="$2"; shift 2 ;;
    --new) new="$2"; shift 2 ;;
    --rounds) rounds="$2"; shift 2 ;;
    --steps) steps="$2"; shift 2 ;;
    -h|--help) sed -n '2,11p' "$0"; exit 0 ;;
    *) echo "side_by_side.sh: unknown argument '$1' (see --help)" >&2; exit 2 ;;
  esac
done
[[ -n $old && -n $new ]] || { echo "side_by_side.sh: give --old and --new build folders" >&2; exit 2; }
find_bin() {  # the executable named $2 anywhere in build $1 (folders moved between versions)
  local b
  b=$(find "$1" -type f -name "$2" -perm -u+x -not -path '*/CMakeFiles/*' | head -1)
  [[ -n $b ]] || { echo "side_by_side.sh: no $2 in $1" >&2; exit 2; }
  echo "$b"
}
config="$root/deploy/configs/bottleneck-directional-srmt.yaml"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
echo "$(nproc) cores: $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs); $rounds rounds"
# One figure of one build: env, model or train. A training run leaves the machine slower for
# a few seconds (the kernel reclaiming its memory), so each is followed by a pause.
measure() {  # kind build label round
  local kind=$1 b=$2 head="{\"build\":\"$3\",\"round\":$4,\"kind\":\"$1\",\"row\":"
  case $kind in
    env) "$(find_bin "$b" srmt_env)" bench --json --threads 1 --seconds 1 --repeats 1 \
           | sed "s/^/$head/; s/\$/}/" >>"$tmp/all.jsonl" ;;
    model) "$(find_bin "$b" srmt_model)" bench --preset bottleneck --json --seconds 2 \
           | sed "s/^/$head/; s/\$/}/" >>"$tmp/all.jsonl" ;;
    train)
      local rate
      rate=$("$(find_bin "$b" srmt_train)" --config "$config" --max-env-steps "$steps" 2>&1 \
        | sed -n 's/^throughput: \([0-9.]*\) agent-steps.*/\1/p')
      echo "$head{\"agent_steps_per_s\":${rate:-0}}}" >>"$tmp/all.jsonl"
      sleep 10 ;;
  esac
}
for r in $(seq 1 "$rounds"); do
  for kind in env model train; do
    if (( r % 2 )); then measure $kind "$old" old "$r"; measure $kind "$new" new "$r"
    else measure $kind "$new" new "$r"; measure $kind "$old" old "$r"; fi
  done
  echo "round $r: done"
done
/usr/bin/python3 - "$tmp/all.jsonl" <<'PY'
import json, statistics, sys
rows = [json.loads(l) for l in open(sys.argv[1]) if l.strip()]
figs = {}
for x in rows:
    r, k = x["row"], x["kind"]
    if k == "env":
        figs.setdefault((f"env {r['scenario']} obs={r['obs']}", "agent-steps/s"), {}).setdefault(x["build"], []).append(r["agent_steps_per_s"])
    elif k == "model":
        figs.setdefault(("model inference (bottleneck)", "agent-steps/s"), {}).setdefault(x["build"], []).append(r["infer_agent_steps_per_s"])
        figs.setdefault(("model training (bottleneck)", "samples/s"), {}).setdefault(x["build"], []).append(r["train_samples_per_s"])
    else:
        figs.setdefault(("srmt_train end to end", "agent-steps/s"), {}).setdefault(x["build"], []).append(r["agent_steps_per_s"])
# Medians, and the best round of each (on a noisy machine the least disturbed run).
print(f"{'figure':48} {'unit':>14} {'old median':>12} {'new median':>12} {'new/old':>8} "
      f"{'old best':>12} {'new best':>12} {'new/old':>8}  per round (old | new)")
for (name, unit), by in figs.items():
    old, new = by.get("old", [0]), by.get("new", [0])
    o, n = statistics.median(old), statistics.median(new)
    bo, bn = max(old), max(new)
    each = " ".join(f"{v:.4g}" for v in old) + " | " + " ".join(f"{v:.4g}" for v in new)
    print(f"{name:48} {unit:>14} {o:12.0f} {n:12.0f} {n / o if o else float('nan'):8.3f} "
          f"{bo:12.0f} {bn:12.0f} {bn / bo if bo else float('nan'):8.3f}  {each}")
PY
