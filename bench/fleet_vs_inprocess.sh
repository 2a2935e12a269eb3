#!/usr/bin/env bash
# End-to-end training speed of the local fleet (srmt_learner + 2 srmt_actor processes over
# Fast DDS, local.xml) against srmt_train in one process (learner + 2 actor threads) on the
# same config, budget and machine, one run each: agent-steps/s of both and their ratio.
# Usage: bench/fleet_vs_inprocess.sh [--build DIR] [--steps N] [--actors N] [--out DIR]
#                                    [--profile FILE]
#   default: build/release, the launch-local short setup (corridors 3..8, batch 2048 x 4,
#   32 envs per actor), 1.2M agent-steps, 2 actors
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
cd "$root"
build=build/release
steps=1200000
actors=2
out=""
profile="$root/deploy/profiles/local.xml"
while [[ $# -gt 0 ]]; do
  case "$1" in
    --build) build="$2"; shift 2 ;;
    --steps) steps="$2"; shift 2 ;;
    --actors) actors="$2"; shift 2 ;;
    --out) out="$2"; shift 2 ;;
    --profile) profile=$(realpath "$2"); shift 2 ;;
    -h|--help) sed -n '2,9p' "$0"; exit 0 ;;
    *) echo "fleet_vs_inprocess: unknown argument '$1'" >&2; exit 2 ;;
  esac
done
out=${out:-$(mktemp -d /tmp/srmt-fleet-bench.XXXXXX)}
mkdir -p "$out"
config=deploy/configs/bottleneck-directional-srmt.yaml
overrides=(--set env.bottleneck_min_length=3 --set env.bottleneck_max_length=8
           --set sampling.batch_size=2048 --set sampling.num_batches_per_epoch=4
           --set sampling.num_workers="$actors" --set sampling.num_envs_per_worker=32
           --set sampling.shuffle_minibatches=true --set experiment.seed=1)
rate() { python3 -c "import json,sys; print(json.load(open(sys.argv[1]))['agent_steps_per_s'])" "$1"; }

echo "== in-process: srmt_train, $actors actor threads, $steps agent-steps =="
"$build/learner/trainer/cli/srmt_train" --config "$config" "${overrides[@]}" --actors "$actors" \
  --max-env-steps "$steps" --run-dir "$out/in-process" > "$out/in-process.log" 2>&1
tail -n 2 "$out/in-process.log"

echo "== fleet: srmt_learner + $actors srmt_actor over DDS, $steps agent-steps =="
domain=$((100 + $$ % 100))
common=(--config "$config" "${overrides[@]}" --experiment bench --domain "$domain"
        --profile "$profile")
pids=()
trap 'for p in "${pids[@]}"; do kill -INT "$p" 2>/dev/null || true; done; wait' INT TERM EXIT
"$build/learner/fleet/srmt_learner" "${common[@]}" --max-env-steps "$steps" \
  --run-dir "$out/fleet" > "$out/learner.log" 2>&1 &
learner=$!
pids+=("$learner")
for ((i = 0; i < actors; i++)); do
  "$build/actor/process/srmt_actor" "${common[@]}" --worker-id "$i" > "$out/actor-$i.log" 2>&1 &
  pids+=("$!")
done
wait "$learner"
wait
trap - INT TERM EXIT
tail -n 1 "$out/learner.log"
if command -v fastdds >/dev/null; then fastdds shm clean >/dev/null 2>&1 || true; fi

in_rate=$(rate "$out/in-process/summary.json")
fleet_rate=$(rate "$out/fleet/summary.json")
python3 - "$in_rate" "$fleet_rate" <<'EOF'
import sys
a, b = float(sys.argv[1]), float(sys.argv[2])
print(f"in-process srmt_train: {a:9.0f} agent-steps/s")
print(f"fleet over DDS:        {b:9.0f} agent-steps/s")
print(f"fleet / in-process:    {b / a:9.2f}x   (goal >= 0.9x)")
EOF
# With no actor giving up on waiting, the fleet trains on srmt_train's batches in its order.
if cmp -s "$out/in-process/final.safetensors" "$out/fleet/final.safetensors"; then
  echo "final weights: identical to srmt_train's, bit for bit"
else
  echo "final weights: differ from srmt_train's (an actor gave up waiting? see actor-*.log)"
fi
echo "logs and run folders in $out"
