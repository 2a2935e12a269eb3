#!/usr/bin/env bash
# The main job on one machine: installs missing packages, builds, trains SRMT on the Bottleneck
# task with a local fleet (srmt_learner + N srmt_actor processes over Fast DDS, local.xml
# profile: shared memory), then evaluates the final weights and the shortest-path baseline on
# the paper's test lengths (3..50, 100..1000) and prints the tables. Everything lands in
# runs/<name>/ (one log per process). Ctrl-C stops the whole fleet cleanly (final weights
# written, no process left, no stale Fast DDS shared-memory files).
# Usage: deploy/launch-local.sh [--name NAME] [--actors N] [--max-env-steps N]
#          [--max-seconds S] [--seed N] [--seeds N] [--domain D] [--paper] [--in-process]
#          [--dashboard PORT]
#   default: deploy/configs/bottleneck-short.yaml (corridors 3..8, directional reward, SRMT
#            core, 1.6M agent-steps, training seed 1), 2 actors
#   --seed N: the training seed (experiment.seed); --seeds N: evaluation seeds per length
#   --paper: the paper's setup (corridors 3..30, Table 1 batch), 2x10^7 agent-steps by default
#   --in-process: the learner and actor threads in one srmt_train process instead of the fleet
#   --dashboard PORT: also run srmt_monitor --http PORT (live curves and workers in a browser)
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
cd "$root"
name="bottleneck-$(date +%Y%m%d-%H%M%S)"
steps=""
max_seconds=3600
seeds=10
train_seed=""
paper=0
in_process=0
actors=2
dashboard=""
domain=$((100 + $$ % 100))
while [[ $# -gt 0 ]]; do
  case "$1" in
    --name) name="$2"; shift 2 ;;
    --actors) actors="$2"; shift 2 ;;
    --max-env-steps) steps="$2"; shift 2 ;;
    --max-seconds) max_seconds="$2"; shift 2 ;;
    --seeds) seeds="$2"; shift 2 ;;
    --seed) train_seed="$2"; shift 2 ;;
    --domain) domain="$2"; shift 2 ;;
    --paper) paper=1; shift ;;
    --in-process) in_process=1; shift ;;
    --dashboard) dashboard="$2"; shift 2 ;;
    -h|--help) sed -n '2,16p' "$0"; exit 0 ;;
    *) echo "launch-local: unknown argument '$1'" >&2; exit 2 ;;
  esac
done
if [[ -n "$train_seed" && ! "$train_seed" =~ ^[0-9]+$ ]]; then
  echo "launch-local: --seed $train_seed: not a non-negative integer" >&2
  exit 2
fi
if [[ -n "$dashboard" ]]; then
  if [[ ! "$dashboard" =~ ^[0-9]+$ ]] || ((dashboard < 1 || dashboard > 65535)); then
    echo "launch-local: --dashboard $dashboard: not a port (1..65535)" >&2
    exit 2
  fi
  if [[ $in_process -eq 1 ]]; then
    echo "launch-local: --dashboard needs the fleet (srmt_train in one process publishes nothing over DDS)" >&2
    exit 2
  fi
fi

deploy/install-deps.sh
build_dir=${SRMT_BUILD_DIR:-build/release}
cmake -S . -B "$build_dir" -G Ninja -DCMAKE_BUILD_TYPE=Release >/dev/null
# Every program the README uses (the tests and the other benchmarks are tests/run.sh's).
cmake --build "$build_dir" -j "$(nproc)" --target srmt_env srmt_train srmt_eval \
  srmt_learner srmt_actor srmt_monitor srmt_model srmt_bc srmt_plot srmt_agent \
  srmt_env_server srmt_env_client srmt_fleet_core bench_conv

run_dir="runs/$name"
mkdir -p "$run_dir"
workers=$actors
[[ $in_process -eq 1 ]] && workers=2
overrides=(--set sampling.num_workers="$workers")
[[ -n "$train_seed" ]] && overrides+=(--set experiment.seed="$train_seed")
# The budget is the config's experiment.train_for_env_steps unless --max-env-steps says.
budget=()
[[ -n "$steps" ]] && budget=(--max-env-steps "$steps")
if [[ $paper -eq 1 ]]; then
  config=deploy/configs/bottleneck-directional-srmt.yaml  # 2x10^7 agent-steps
else
  # The short setup the `learning` tests check on 10 seeds (SeedsLearning.*): 1.6M agent-steps.
  config=deploy/configs/bottleneck-short.yaml
fi
steps=${steps:-"the config's"}

shm_files() { ls /dev/shm 2>/dev/null | grep -E '^(sem\.)?(fastrtps_|fast_datasharing_)' | sort || true; }

if [[ $in_process -eq 1 ]]; then
  echo "== training in one process: $config ${overrides[*]} for $steps agent-steps =="
  "$build_dir/learner/trainer/cli/srmt_train" --config "$config" "${overrides[@]}" \
    "${budget[@]}" --max-seconds "$max_seconds" --run-dir "$run_dir/train" \
    2>&1 | tee "$run_dir/train.log"
else
  experiment="$name"
  profile="$root/deploy/profiles/local.xml"
  common=(--config "$config" "${overrides[@]}" --experiment "$experiment" --domain "$domain"
          --profile "$profile")
  shm_files > "$run_dir/shm-before.txt"
  pids=()
  stopping=0
  # Ctrl-C reaches every process of the foreground group; the trap makes sure each one ends:
  # SIGINT to whatever still runs, up to 60 s for the learner's final weights, then SIGKILL.
  stop_fleet() {
    local why=$1
    [[ $stopping -eq 1 ]] && return
    stopping=1
    echo
    echo "== stopping the fleet ($why) =="
    for p in "${pids[@]}"; do kill -INT "$p" 2>/dev/null || true; done
    for _ in $(seq 1 600); do
      local alive=0
      for p in "${pids[@]}"; do kill -0 "$p" 2>/dev/null && alive=1; done
      [[ $alive -eq 0 ]] && break
      sleep 0.1
    done
    for p in "${pids[@]}"; do
      if kill -0 "$p" 2>/dev/null; then
        echo "launch-local: process $p did not stop in 60 s; killing it" >&2
        kill -KILL "$p" 2>/dev/null || true
      fi
    done
    for p in "${pids[@]}"; do wait "$p" 2>/dev/null || true; done
  }
  interrupted=0
  trap 'interrupted=1; stop_fleet "interrupted"' INT TERM
  trap 'stop_fleet "exit"' EXIT

  echo "== fleet: srmt_learner + $actors srmt_actor over DDS (domain $domain, local.xml) =="
  echo "== $config ${overrides[*]} for $steps agent-steps; logs in $run_dir/ =="
  # The learner's output goes to the terminal and its log; tee ignores Ctrl-C so that the
  # learner's last lines (and final weights) are not cut off by a closed pipe.
  "$build_dir/learner/fleet/srmt_learner" "${common[@]}" "${budget[@]}" \
    --max-seconds "$max_seconds" --run-dir "$run_dir/train" \
    > >(trap '' INT TERM; exec tee "$run_dir/learner.log") 2>&1 &
  learner=$!
  pids+=("$learner")
  for ((i = 0; i < actors; i++)); do
    "$build_dir/actor/process/srmt_actor" "${common[@]}" --worker-id "$i" \
      --learner-timeout 60 > "$run_dir/actor-$i.log" 2>&1 &
    pids+=("$!")
  done
  if [[ -n "$dashboard" ]]; then
    "$build_dir/learner/monitor/srmt_monitor" --domain "$domain" --profile "$profile" \
      --experiment "$experiment" --http "$dashboard" --until-finished \
      > "$run_dir/monitor.log" 2>&1 &
    monitor=$!
    pids+=("$monitor")
    # Its address once it listens; a port in use ends it at once (said, and training goes on).
    for _ in $(seq 1 50); do
      grep -q "dashboard at" "$run_dir/monitor.log" 2>/dev/null && break
      kill -0 "$monitor" 2>/dev/null || break
      sleep 0.1
    done
    if url=$(grep -o "http://[^ ]*" "$run_dir/monitor.log" 2>/dev/null | head -1) && [[ -n "$url" ]]; then
      echo "== dashboard: $url while training runs (srmt_monitor, log $run_dir/monitor.log) =="
    else
      echo "launch-local: the dashboard did not start: $(tail -n 1 "$run_dir/monitor.log" 2>/dev/null)" >&2
    fi
  fi
  set +e
  while kill -0 "$learner" 2>/dev/null; do
    wait "$learner"
    [[ $interrupted -eq 1 ]] && break
  done
  set -e
  # The learner said "finished"; the actors end by themselves. stop_fleet covers stragglers.
  for _ in $(seq 1 100); do
    alive=0
    for p in "${pids[@]}"; do kill -0 "$p" 2>/dev/null && alive=1; done
    [[ $alive -eq 0 ]] && break
    sleep 0.1
  done
  stop_fleet "run over"
  trap - INT TERM EXIT
  for ((i = 0; i < actors; i++)); do tail -n 1 "$run_dir/actor-$i.log"; done
  # Fast DDS leaves its port files (and the segments of a process that died) in /dev/shm;
  # the fleet's processes are all gone, so whatever `fastdds shm clean` finds unused goes.
  if command -v fastdds >/dev/null; then fastdds shm clean >/dev/null 2>&1 || true; fi
  shm_files > "$run_dir/shm-after.txt"
  # New files still mapped by a live process belong to someone else's run (other fleets or
  # tests on this host): every process of this run has exited.
  stale=""
  others=""
  for f in $(comm -13 "$run_dir/shm-before.txt" "$run_dir/shm-after.txt"); do
    # X_el is X's lock file (opened, not mapped): in use when X is.
    if grep -qs "/dev/shm/${f%_el}" /proc/[0-9]*/maps; then others+=" $f"; else stale+=" $f"; fi
  done
  if [[ -z "$stale" ]]; then
    echo "shared memory: no Fast DDS file left in /dev/shm by this run${others:+ (in use by other processes:$others)}"
  else
    echo "shared memory: files left in /dev/shm:$stale" >&2
  fi
  if [[ $interrupted -eq 1 ]]; then
    echo "stopped by Ctrl-C; final weights: $run_dir/train/final.safetensors"
    exit 130
  fi
fi
echo
echo "== trained SRMT policy on the Bottleneck test lengths ($seeds seeds each), sampled actions =="
"$build_dir/actor/eval/srmt_eval" --checkpoint "$run_dir/train/final.safetensors" \
  --set bottleneck --seeds "$seeds" --csv "$run_dir/eval.csv" --json "$run_dir/eval.json" \
  --plot "$run_dir/plots"
echo
# Sampled actions keep the policy's exploration; on the longest corridors the 2L+100 step limit
# leaves 100 steps of slack for it over about 2L moves, so the greedy table is printed too.
echo "== the same policy, greedy actions =="
"$build_dir/actor/eval/srmt_eval" --checkpoint "$run_dir/train/final.safetensors" \
  --set bottleneck --seeds "$seeds" --greedy --json "$run_dir/eval-greedy.json"
echo
echo "== shortest-path baseline on the same lengths =="
"$build_dir/actor/eval/srmt_eval" --policy shortest-path --set bottleneck --seeds "$seeds" \
  --csv "$run_dir/baseline.csv" --json "$run_dir/baseline.json"
echo
echo "results in $run_dir/ (train/ holds config.yaml, metrics.jsonl, final.safetensors;" \
  "learner.log, actor-*.log)"
