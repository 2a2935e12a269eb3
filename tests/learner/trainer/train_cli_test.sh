#!/usr/bin/env bash
# srmt_train's run folder end to end: a run without --run-dir gets runs/<experiment>-<time>/
# (printed first) and --no-run-dir writes nothing; a run stopped by SIGINT and resumed with
# --resume alone keeps the budget and evaluation flags it was started with (options.json);
# the progress line's ETA honours --max-seconds.
# Usage: train_cli_test.sh BUILD_DIR SOURCE_DIR
set -uo pipefail
B=$1 S=$2
T="$B/learner/trainer/cli/srmt_train"
C="$S/deploy/configs/bottleneck-sparse-srmt.yaml"
small=(--set sampling.num_workers=1 --set sampling.batch_size=1024 --set sampling.num_batches_per_epoch=2)
W=$(mktemp -d /tmp/srmt_train_cli.XXXXXX)
pid=""
cleanup() {
  [[ -n "$pid" ]] && kill -KILL "$pid" 2>/dev/null
  rm -rf "$W"
}
trap cleanup EXIT
fail() { echo "FAIL: $*"; for f in "$W"/*.log; do echo "---- $f"; tail -15 "$f"; done; exit 1; }
cd "$W" || exit 1

# 1. The default run folder, named and printed before training starts.
"$T" --config "$C" --max-env-steps 20000 "${small[@]}" > default.log 2>&1 || fail "default run failed"
first=$(head -1 default.log)
[[ "$first" =~ ^run\ folder:\ (runs/bottleneck-sparse-srmt-[0-9]{8}-[0-9]{6})$ ]] ||
  fail "first line is not the run folder: $first"
dir=${BASH_REMATCH[1]}
for f in config.yaml options.json metrics.jsonl final.safetensors summary.json; do
  [[ -f "$dir/$f" ]] || fail "no $dir/$f"
done
grep -q '"--max-env-steps": "20000"' "$dir/options.json" || fail "options.json: $(cat "$dir/options.json")"
# --max-env-steps is the config key experiment.train_for_env_steps: the run's config holds it.
grep -qE '^ +train_for_env_steps: 20000$' "$dir/config.yaml" ||
  fail "config.yaml does not hold --max-env-steps: $(grep train_for "$dir/config.yaml")"
"$T" --config "$C" --max-env-steps 20000 --no-run-dir "${small[@]}" > none.log 2>&1 || fail "--no-run-dir failed"
[[ $(ls runs | wc -l) -eq 1 ]] || fail "--no-run-dir made a folder: $(ls runs)"
grep -q "run folder" none.log && fail "--no-run-dir printed a run folder"

# 2. Stopped early, then resumed with --resume alone: the run's own budget and --eval-seeds.
budget=120000
"$T" --config "$C" --run-dir run --max-env-steps $budget --eval-seeds 1 --checkpoint-every-s 0 \
  "${small[@]}" > first.log 2>&1 &
pid=$!
for ((i = 0; i < 600; i++)); do
  compgen -G "run/checkpoints/ckpt-*/" > /dev/null && break
  kill -0 "$pid" 2>/dev/null || fail "the run ended before its first checkpoint"
  sleep 0.1
done
kill -INT "$pid"
wait "$pid"
pid=""
stopped=$(sed -n 's/^ *"agent_steps": *\([0-9]*\).*/\1/p' run/summary.json)
[[ -n "$stopped" && $stopped -lt $budget ]] || fail "the run was not stopped short of $budget (${stopped:-no summary})"
rm -f run/eval.csv
timeout 120 "$T" --resume run > resumed.log 2>&1 || fail "the resumed run failed (or ran on past 120 s)"
grep -q "^the run's own flags: .*--max-env-steps $budget" resumed.log || fail "the budget was not kept"
trained=$(sed -n 's/^ *"agent_steps": *\([0-9]*\).*/\1/p' run/summary.json)
[[ $trained -ge $budget && $trained -lt $((budget + 20000)) ]] ||
  fail "the resumed run trained $trained agent-steps, not the run's $budget"
[[ -f run/eval.csv ]] || fail "--eval-seeds was not kept: no eval.csv"

# 3. The ETA under --max-seconds: never more than the time left.
"$T" --config "$C" --no-run-dir --max-seconds 4 --max-env-steps 1000000000 --progress-every 0.5 \
  "${small[@]}" > eta.log 2>&1 || fail "the timed run failed"
etas=$(sed -n 's/.*| ETA *\([0-9hms]*\) |.*/\1/p' eta.log)
[[ $(echo "$etas" | grep -c .) -ge 3 ]] || fail "fewer than 3 ETAs shown"
while read -r e; do
  [[ "$e" =~ ^[0-9]s$ ]] || fail "ETA $e exceeds the 4 s budget"
  (( ${e%s} <= 4 )) || fail "ETA $e exceeds the 4 s budget"
done <<< "$etas"
echo "PASSED"
