#!/usr/bin/env bash
# Soak of the local fleet (srmt_learner + 2 srmt_actor + srmt_monitor over local.xml, the
# short Bottleneck setup with an unbounded step budget) for SECONDS (default one hour): the
# resident memory (VmRSS) of every process sampled every 10 s into runs/<name>/rss.csv; passes
# when each process grew less than 5% from the end of the warm-up (the first 10%, at least
# 60 s) to its largest later sample.
# Usage: tests/soak/soak_fleet.sh BUILD_DIR [--seconds S] [--name NAME]
set -euo pipefail
root=$(cd "$(dirname "$0")/../.." && pwd)
build=$(cd "${1:?build dir}" && pwd); shift
seconds=3600
name="soak-$(date +%Y%m%d-%H%M%S)"
while [[ $# -gt 0 ]]; do
  case "$1" in
    --seconds) seconds=$2; shift 2 ;;
    --name) name=$2; shift 2 ;;
    *) echo "soak_fleet: unknown argument $1" >&2; exit 2 ;;
  esac
done
run="$root/runs/$name"
mkdir -p "$run"
domain=$((10 + $$ % 200))
common=(--config "$root/deploy/configs/bottleneck-directional-srmt.yaml"
        --set env.bottleneck_min_length=3 --set env.bottleneck_max_length=8
        --set sampling.batch_size=2048 --set sampling.num_batches_per_epoch=4
        --set sampling.num_workers=2 --set sampling.num_envs_per_worker=32
        --experiment "$name" --domain "$domain" --profile "$root/deploy/profiles/local.xml")
pids=() names=()
start() {
  local n=$1; shift
  "$@" > "$run/$n.log" 2>&1 &
  pids+=($!) names+=("$n")
}
stop() { for p in "${pids[@]}"; do kill -TERM "$p" 2> /dev/null || true; done; wait || true; }
trap stop EXIT INT TERM
start learner "$build/learner/fleet/srmt_learner" "${common[@]}" --max-env-steps 100000000000 \
  --max-seconds $((seconds + 60)) --run-dir "$run/learner" --progress-every 60
start actor-0 "$build/actor/process/srmt_actor" "${common[@]}" --worker-id 0 --progress-every 60
start actor-1 "$build/actor/process/srmt_actor" "${common[@]}" --worker-id 1 --progress-every 60
start monitor "$build/learner/monitor/srmt_monitor" --domain "$domain" \
  --profile "$root/deploy/profiles/local.xml" --experiment "$name" --refresh 60 \
  --jsonl "$run/monitor.jsonl"
echo "t_s,$(IFS=,; echo "${names[*]}")" > "$run/rss.csv"
t0=$(date +%s)
while true; do
  now=$(( $(date +%s) - t0 ))
  row="$now"
  for p in "${pids[@]}"; do
    row+=",$(awk '/^VmRSS/{print $2}' "/proc/$p/status" 2> /dev/null || echo 0)"
  done
  echo "$row" >> "$run/rss.csv"
  [[ $now -ge $seconds ]] && break
  sleep 10
done
stop
trap - EXIT INT TERM
python3 - "$run/rss.csv" "$seconds" << 'PY'
import csv, sys
rows = list(csv.DictReader(open(sys.argv[1])))
warm = max(60, 0.1 * float(sys.argv[2]))
ok = True
for name in rows[0]:
    if name == "t_s":
        continue
    after = [int(r[name]) for r in rows if float(r["t_s"]) >= warm and int(r[name]) > 0]
    if len(after) < 2:
        print(f"{name}: too few samples after the warm-up"); ok = False; continue
    base, peak = after[0], max(after)
    growth = 100.0 * (peak - base) / base
    print(f"{name}: RSS {base / 1024:.1f} MiB after warm-up, peak {peak / 1024:.1f} MiB later "
          f"(+{growth:.1f}%), last {after[-1] / 1024:.1f} MiB")
    ok &= growth < 5.0
print("PASSED" if ok else "FAILED: a process grew 5% or more")
sys.exit(0 if ok else 1)
PY
