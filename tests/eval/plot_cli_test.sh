#!/usr/bin/env bash
# srmt_plot end to end: two evaluation tables and a baseline on one chart with a legend, two
# runs' learning curves overlaid, and an error naming a file that is not a table.
# Usage: plot_cli_test.sh BUILD_DIR
set -uo pipefail
B=$1
P="$B/env_server/cli/srmt_plot" E="$B/env_server/cli/srmt_env"
W=$(mktemp -d /tmp/srmt_plot.XXXXXX)
trap 'rm -rf "$W"' EXIT
fail() { echo "FAIL: $*"; exit 1; }
"$E" eval --policy shortest-path --set bottleneck --seeds 2 --json "$W/sp.json" > /dev/null || fail "eval sp"
"$E" eval --policy random --set bottleneck --seeds 2 --json "$W/random.json" > /dev/null || fail "eval random"
"$P" eval "$W/random.json" --label "random walk" --baseline "$W/sp.json" --metric csr --out "$W/csr.svg" ||
  fail "srmt_plot eval"
grep -q ">random walk</text>" "$W/csr.svg" || fail "no legend entry for the labelled table"
grep -q ">sp</text>" "$W/csr.svg" || fail "no legend entry for the baseline"
grep -q "stroke-dasharray" "$W/csr.svg" || fail "the baseline is not dashed"
grep -q "corridor length L (log scale)" "$W/csr.svg" || fail "no x axis title"
for r in a b; do
  mkdir -p "$W/$r"
  for k in 1 2 3; do echo "{\"agent_steps\": $((k * 1000)), \"csr\": 0.$k, \"loss\": 0.$((4 - k))}"; done > "$W/$r/metrics.jsonl"
done
"$P" curves "$W/a" "$W/b" --out "$W/curves" > "$W/curves.log" || fail "srmt_plot curves"
[[ -f "$W/curves/csr.svg" && -f "$W/curves/loss.svg" ]] || fail "curves missing: $(ls "$W/curves")"
grep -q ">b</text>" "$W/curves/csr.svg" || fail "no legend entry for run b"
# The folder deploy/launch-local.sh makes: the run's files in its train/.
mkdir -p "$W/launch/train" && cp "$W/a/metrics.jsonl" "$W/launch/train/"
"$P" curves "$W/launch" "$W/b" --out "$W/launch-curves" > /dev/null || fail "srmt_plot curves on a launch-local folder"
grep -q ">launch</text>" "$W/launch-curves/csr.svg" || fail "the launch-local run is not labelled by its folder"
out=$("$P" curves "$W/curves" --out "$W/none" 2>&1) && fail "a folder without metrics was taken"
[[ "$out" == *"no metrics.jsonl in"*"train/ or learner/"* ]] || fail "no hint where metrics are looked for: $out"
out=$("$P" eval "$W/a/metrics.jsonl" --metric csr --out "$W/x.svg" 2>&1) && fail "a metrics file was taken for a table"
[[ "$out" == *"metrics.jsonl"* ]] || fail "the error does not name the file: $out"
echo PASSED
