#!/usr/bin/env bash
# Environment throughput: srmt_env bench on the three scenarios (Bottleneck L=30; random 20x20;
# a 65x65 maze), default and SRMT observations, 1 and 2 threads, with ratios against POGEMA.
# POGEMA is measured in the same run when `import pogema` works (put a POGEMA checkout and its
# dependencies on PYTHONPATH); the ratios against the reference figures quoted in the issue
# (POGEMA on this machine class, one core) are printed either way.
# Usage: bench/env_throughput.sh [build_dir]
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=${1:-$root/build/release}
bin=$build/env_server/cli/srmt_env
[[ -x $bin ]] || { echo "missing $bin: build first (tests/run.sh or cmake --build)" >&2; exit 1; }
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

"$bin" bench --json --threads 1 --seconds 2 --repeats 5 --dump-scenarios "$tmp/scenarios" >"$tmp/t1.jsonl"
"$bin" bench --json --threads 2 --envs 32 --seconds 2 --repeats 5 >"$tmp/t2.jsonl"
if /usr/bin/python3 -c "import pogema" 2>/dev/null; then
  /usr/bin/python3 "$root/bench/pogema_env_bench.py" --scenario-dir "$tmp/scenarios" --json \
    --seconds 5 2>/dev/null >"$tmp/pogema.jsonl" || : >"$tmp/pogema.jsonl"
else
  : >"$tmp/pogema.jsonl"
fi

/usr/bin/python3 - "$tmp" <<'PY'
import json, sys, os
tmp = sys.argv[1]
def load(name):
    p = os.path.join(tmp, name)
    return [json.loads(l) for l in open(p) if l.strip()]
t1, t2, pg = load("t1.jsonl"), load("t2.jsonl"), load("pogema.jsonl")
# POGEMA on one core, as quoted in the foundation issue (default obs / SRMT preprocessing).
ref = {("bottleneck-L30-2a", "default"): 72e3, ("random-20x20-d0.3-64a", "default"): 144e3,
       ("maze-65x65-64a", "default"): 136e3, ("bottleneck-L30-2a", "srmt"): 21e3,
       ("random-20x20-d0.3-64a", "srmt"): 29e3, ("maze-65x65-64a", "srmt"): 16e3}
goal = {"default": 100, "srmt": 30}
live = {(r["scenario"], r["obs"]): r["agent_steps_per_s"] for r in pg}
two = {(r["scenario"], r["obs"]): r["agent_steps_per_s"] for r in t2}
print(f"{'scenario':24s} {'obs':8s} {'1 thread':>12s} {'2 threads':>12s} {'x ref':>7s} {'goal':>5s} {'POGEMA now':>11s} {'x now':>7s}")
for r in t1:
    k = (r["scenario"], r["obs"])
    v = r["agent_steps_per_s"]
    now = live.get(k)
    print(f"{k[0]:24s} {k[1]:8s} {v:12.3g} {two.get(k, float('nan')):12.3g} {v / ref[k]:7.0f} "
          f"{goal[k[1]]:5d} {now if now else float('nan'):11.3g} "
          f"{(v / now) if now else float('nan'):7.0f}")
print("agent-steps/s (env steps x agents), median of 5 timed runs; 'x ref': 1-thread figure over "
      "POGEMA's quoted one-core figure; 'x now': over POGEMA measured in this run (default obs only)")
PY
