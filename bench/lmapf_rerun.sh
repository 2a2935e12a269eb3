#!/usr/bin/env bash
# Runs every shipped method on every instance of the LMAPF suite into one results folder, set by
# set, and resumes: a (method, set) whose <out>/<set>/<method>.json exists is skipped, so the
# same command continues after an interruption. Sets go in the order given, every method on a
# set before the next set. Then the six metrics of everything in the folder.
# Usage: bench/lmapf_rerun.sh [--out DIR] [--sets "random mazes ..."] [--methods "pibt ..."]
#        [--threads N]
# Methods: pibt follower-planner shortest-path SRMT-BC SRMT-FlwrPlan SRMT-FlwrPlan-T0.7, and
# (not by default) SRMT-FlwrPlan-CS-PIBT, the greedy policy under the CS-PIBT shield
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
cd "$root"
out=docs/results/lmapf
sets="random mazes movingai puzzles pathfinding warehouse"
methods="pibt follower-planner shortest-path SRMT-FlwrPlan-T0.7 SRMT-BC SRMT-FlwrPlan"
threads=2
while [[ $# -gt 0 ]]; do
  case "$1" in
    --out) out=$2; shift 2 ;;
    --sets) sets=$2; shift 2 ;;
    --methods) methods=$2; shift 2 ;;
    --threads) threads=$2; shift 2 ;;
    *) echo "lmapf_rerun.sh: unknown argument '$1'" >&2; exit 2 ;;
  esac
done
B=${SRMT_BUILD_DIR:-build/release}
ENV=$B/env_server/cli/srmt_env
EVAL=$B/actor/eval/srmt_eval
for p in "$ENV" "$EVAL"; do
  [[ -x $p ]] || { echo "lmapf_rerun.sh: $p is not built (run tests/run.sh or deploy/launch-local.sh first)" >&2; exit 1; }
done
declare -A folder=([random]=01-random [mazes]=02-mazes [warehouse]=03-warehouse
                   [movingai]=04-movingai [puzzles]=05-puzzles [pathfinding]=06-pathfinding)
BC=data/weights/srmt-lmapf-lite-bc/weights.safetensors
FP=data/weights/srmt-flwrplan-lmapf-lite/weights.safetensors
mkdir -p "$out"
for set in $sets; do
  [[ -n ${folder[$set]:-} ]] || { echo "lmapf_rerun.sh: unknown set '$set'" >&2; exit 2; }
  for m in $methods; do
    if [[ -f $out/${folder[$set]}/$m.json ]]; then
      echo "== $m on $set: done before, kept"
      continue
    fi
    echo "== $m on $set ($(date -u +%H:%M:%S))"
    case "$m" in
      pibt|follower-planner|shortest-path)
        "$ENV" lmapf --policy "$m" --sets "$set" --out "$out" --threads "$threads" ;;
      SRMT-BC)
        "$EVAL" --checkpoint "$BC" --suite lmapf --sets "$set" --name "$m" --out "$out" \
          --threads "$threads" ;;
      SRMT-FlwrPlan)
        "$EVAL" --checkpoint "$FP" --path-planner follower --suite lmapf --sets "$set" \
          --name "$m" --out "$out" --threads "$threads" ;;
      SRMT-FlwrPlan-T0.7)
        "$EVAL" --checkpoint "$FP" --path-planner follower --temperature 0.7 --suite lmapf \
          --sets "$set" --name "$m" --out "$out" --threads "$threads" ;;
      SRMT-FlwrPlan-CS-PIBT)
        "$EVAL" --checkpoint "$FP" --path-planner follower --greedy --shield \
          --suite lmapf --sets "$set" --name "$m" --out "$out" --threads "$threads" ;;
      *) echo "lmapf_rerun.sh: unknown method '$m'" >&2; exit 2 ;;
    esac
  done
done
"$ENV" lmapf --summarize --out "$out"
