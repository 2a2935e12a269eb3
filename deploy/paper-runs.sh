#!/usr/bin/env bash
# The paper's Bottleneck runs (Sec. 4.1, Figures 3, 4, 7-9): train each (reward, core) config of
# deploy/configs with K training seeds for its full budget (experiment.train_for_env_steps,
# 2x10^7 agent-steps), evaluate each run's final weights on the corridor lengths 3..50 and
# 100..1000 (episode length 2L+100), and print the table of mean and 95% CI across seeds; the
# figures (one SVG per reward and metric, all cores on one chart) go to --plots.
#
#   deploy/paper-runs.sh --seeds 3                       # sparse, directional x 5 cores x 3 seeds
#   deploy/paper-runs.sh --seeds 3 --rewards "dense directional_negative moving_negative"
#   deploy/paper-runs.sh --rewards sparse --cores "srmt gru" --seeds 2
#   deploy/paper-runs.sh --seeds 3 --summary-only        # the table and plots of finished runs
#   nohup nice -n 19 deploy/paper-runs.sh --seeds 3 > runs/paper/sweep.log 2>&1 &   # background
#   deploy/paper-runs.sh --seeds 3 --results docs/results/bottleneck-seeds   # as committed
#
# Options: --seeds K (training seeds 42, 43, ..., default 1), --first-seed S, --rewards, --cores,
# --eval-seeds N (episode seeds per length, default 10), --lengths "3 5 ..." (default the
# paper's), --set key=value (training overrides), --out DIR (default runs/paper), --plots DIR
# (default OUT/plots, or RESULTS), --results DIR (a finished run's small files, eval and summary,
# are copied to DIR/runs/<run>/; a run found there counts as done), --build DIR, --no-build.
#
# Run folders are OUT/<reward>-<core>-s<seed>/ (train.log, config.yaml, metrics.jsonl,
# checkpoints/, final.safetensors, summary.json, eval.csv/json/txt, plots/). The sweep resumes:
# a run with eval.json is skipped, an interrupted run resumes from its last checkpoint
# (srmt_train --resume), a run killed before its first checkpoint starts again. Ctrl-C or
# SIGTERM stops the current training at a checkpoint and ends the sweep; run it again to go on.
set -euo pipefail
cd "$(dirname "$0")/.."
root="$PWD"

rewards="sparse directional" cores="srmt rmt attention empty gru"
seeds=1 first_seed=42 eval_seeds=10 lengths="" out="$root/runs/paper" plots="" results=""
build_dir="$root/build/release" build=1 summary_only=0 extra=()
while [[ $# -gt 0 ]]; do
  case "$1" in
    --rewards) rewards="$2"; shift 2 ;;
    --cores) cores="$2"; shift 2 ;;
    --seeds) seeds="$2"; shift 2 ;;
    --first-seed) first_seed="$2"; shift 2 ;;
    --eval-seeds) eval_seeds="$2"; shift 2 ;;
    --lengths) lengths="$2"; shift 2 ;;
    --out) out="$2"; shift 2 ;;
    --plots) plots="$2"; shift 2 ;;
    --results) results="$2"; shift 2 ;;
    --build) build_dir="$2"; shift 2 ;;
    --no-build) build=0; shift ;;
    --summary-only) summary_only=1; shift ;;
    --set) extra+=(--set "$2"); shift 2 ;;
    -h|--help) awk 'NR > 1 && /^#/ { sub(/^# ?/, ""); print; next } NR > 1 { exit }' "$0"; exit 0 ;;
    *) echo "paper-runs.sh: unknown argument '$1' (see --help)" >&2; exit 2 ;;
  esac
done
for n in "$seeds:--seeds" "$first_seed:--first-seed" "$eval_seeds:--eval-seeds"; do
  [[ "${n%%:*}" =~ ^[0-9]+$ ]] || { echo "paper-runs.sh: ${n##*:} wants a whole number, got '${n%%:*}'" >&2; exit 2; }
done
[[ $seeds -ge 1 && $eval_seeds -ge 1 ]] || { echo "paper-runs.sh: --seeds and --eval-seeds must be at least 1" >&2; exit 2; }
for reward in $rewards; do
  for core in $cores; do
    [[ -f "$root/deploy/configs/bottleneck-$reward-$core.yaml" ]] || {
      echo "paper-runs.sh: no config deploy/configs/bottleneck-$reward-$core.yaml (rewards: sparse dense directional directional_negative moving_negative; cores: srmt rmt attention empty gru)" >&2
      exit 2
    }
  done
done
mkdir -p "$out"
out=$(cd "$out" && pwd)
if [[ -n "$results" ]]; then
  mkdir -p "$results/runs"
  results=$(cd "$results" && pwd)
fi
plots="${plots:-${results:-$out/plots}}"

# Seeds outermost: the first pass gives every (reward, core) one run, later passes add seeds.
runs=()
for ((s = first_seed; s < first_seed + seeds; s++)); do
  for reward in $rewards; do
    for core in $cores; do runs+=("$reward:$core:$s"); done
  done
done

# Signals stop the child at a checkpoint (srmt_train writes one on its first SIGINT/SIGTERM and
# dies on a second), then the sweep. The child runs in a session of its own, so that a signal to
# the sweep's process group (Ctrl-C, kill -- -PGID) reaches it once, from here.
stopping=0 child=""
on_signal() {
  stopping=1
  if [[ -n "$child" ]]; then kill -TERM "$child" 2>/dev/null || true; fi
}
trap on_signal INT TERM
run_child() {  # run_child LOG CMD...: CMD's output appended to LOG; returns CMD's status
  local log="$1"
  shift
  # A session of its own is an autogroup of its own (Linux with autogroup scheduling), where
  # the nice value only ranks it against itself: `nice -n 19 deploy/paper-runs.sh` then took
  # a full core from other work. So the new session's autogroup gets this script's nice value
  # before the command starts.
  setsid bash -c 'echo "$0" > /proc/self/autogroup 2> /dev/null; exec "$@"' "$(nice)" "$@" \
    >> "$log" 2>&1 < /dev/null &
  child=$!
  local rc=0
  while true; do
    wait "$child" && rc=0 || rc=$?
    kill -0 "$child" 2>/dev/null || break  # wait returned for a signal: wait on
  done
  child=""
  return $rc
}

# The budget the run folder's resolved config asks for, and what its summary says was trained.
budget_of() { sed -n 's/^  train_for_env_steps: *\([0-9]*\).*/\1/p' "$1/config.yaml" | head -1; }
trained_of() { sed -n 's/^ *"agent_steps": *\([0-9]*\).*/\1/p' "$1/summary.json" 2>/dev/null | head -1; }

if [[ $summary_only -eq 0 ]]; then
  if [[ $build -eq 1 ]]; then
    "$root/deploy/install-deps.sh"
    cmake --preset release >/dev/null
    # srmt_fleet_core: the statistics paper_summary.py takes from the build (srmt_fleet.stats).
    cmake --build "$build_dir" -j "$(nproc)" --target srmt_train srmt_eval srmt_fleet_core
  fi
  train="$build_dir/learner/trainer/cli/srmt_train" eval="$build_dir/actor/eval/srmt_eval"
  [[ -x "$train" && -x "$eval" ]] || { echo "paper-runs.sh: no $train or $eval (build first, or drop --no-build)" >&2; exit 2; }
  for rcs in "${runs[@]}"; do
    IFS=: read -r reward core seed <<< "$rcs"
    config="$root/deploy/configs/bottleneck-$reward-$core.yaml"
    dir="$out/$reward-$core-s$seed"
    name="$reward/$core seed $seed"
    if [[ -f "$dir/eval.json" || ( -n "$results" && -f "$results/runs/${dir##*/}/eval.json" ) ]]; then
      echo "== $name: done before, skipped"
      continue
    fi
    mkdir -p "$dir"
    if compgen -G "$dir/checkpoints/ckpt-*/" > /dev/null; then
      echo "== $name: resuming the interrupted training ($dir)"
      cmd=("$train" --resume "$dir" "${extra[@]}")
    else
      echo "== $name: training ($config, seed $seed)"
      rm -f "$dir/train.log" "$dir/summary.json" "$dir/final.safetensors"
      cmd=("$train" --config "$config" --run-dir "$dir" --set "experiment.seed=$seed"
           --set "experiment.name=bottleneck-$reward-$core-s$seed" "${extra[@]}")
    fi
    rc=0
    run_child "$dir/train.log" "${cmd[@]}" || rc=$?
    if [[ $stopping -eq 1 ]]; then
      echo "== $name: stopped; run the same command again to resume from its last checkpoint" >&2
      exit 130
    fi
    if [[ $rc -ne 0 ]]; then
      echo "paper-runs.sh: $name: srmt_train failed (exit $rc); its log: $dir/train.log" >&2
      tail -5 "$dir/train.log" >&2
      exit 1
    fi
    budget=$(budget_of "$dir") trained=$(trained_of "$dir")
    if [[ -z "$trained" || -z "$budget" || "$trained" -lt "$budget" ]]; then
      echo "paper-runs.sh: $name: training ended at ${trained:-?} of ${budget:-?} agent-steps (see $dir/train.log); run again to resume" >&2
      exit 1
    fi
    echo "== $name: trained $trained agent-steps; evaluating (${lengths:-3..50, 100..1000}, $eval_seeds seeds each)"
    len_args=()
    if [[ -n "$lengths" ]]; then read -r -a len_args <<< "$lengths"; len_args=(--lengths "${len_args[@]}"); fi
    : > "$dir/eval.txt"
    run_child "$dir/eval.txt" "$eval" --checkpoint "$dir/final.safetensors" --set bottleneck \
      --seeds "$eval_seeds" "${len_args[@]}" --csv "$dir/eval.csv" --json "$dir/eval.json.tmp" \
      --plot "$dir/plots" || rc=$?
    if [[ $stopping -eq 1 ]]; then echo "== $name: stopped during evaluation" >&2; exit 130; fi
    [[ $rc -eq 0 ]] || { echo "paper-runs.sh: $name: srmt_eval failed (exit $rc); see $dir/eval.txt" >&2; exit 1; }
    mv "$dir/eval.json.tmp" "$dir/eval.json"
    if [[ -n "$results" ]]; then
      keep="$results/runs/${dir##*/}"
      mkdir -p "$keep.tmp"
      cp "$dir/config.yaml" "$dir/summary.json" "$dir/eval.csv" "$dir/eval.txt" "$keep.tmp/"
      grep -v '^\[fleet' "$dir/train.log" | tail -40 > "$keep.tmp/train-tail.log" || true
      cp "$dir/eval.json" "$keep.tmp/"  # last: its presence marks the copy complete
      rm -rf "$keep" && mv "$keep.tmp" "$keep"
    fi
  done
fi

# Debian's python3 (with python3-numpy, which srmt_fleet imports), as the build's package wants.
py=python3
[[ -x /usr/bin/python3 ]] && py=/usr/bin/python3
export SRMT_BUILD_DIR="$build_dir"
if [[ -n "$results" ]]; then
  "$py" "$root/deploy/paper_summary.py" --out "$results/runs" --plots "$plots" --runs "${runs[@]}"
else
  "$py" "$root/deploy/paper_summary.py" --out "$out" --plots "$plots" --runs "${runs[@]}"
fi
