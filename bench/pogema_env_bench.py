#!/usr/bin/env python3
"""Agent-steps/s of POGEMA on `srmt_env bench` scenarios, for a same-machine baseline.

POGEMA is not a Debian package, so this runs only where the user has put POGEMA and its
dependencies on PYTHONPATH; bench/env_throughput.sh calls it when `import pogema` works.

    bench/pogema_env_bench.py --scenario-dir DIR [--seconds 3] [--json]
"""
import argparse
import contextlib
import glob
import json
import os
import sys
import time

import numpy as np


def measure(sc, seconds):
    from pogema import GridConfig, pogema_v0

    kw = dict(
        map=sc["grid"],
        collision_system=sc.get("collision_system", "priority"),
        on_target=sc.get("on_target", "finish"),
        obs_radius=sc.get("obs_radius", 5),
        max_episode_steps=sc.get("max_episode_steps", 64),
        seed=sc.get("seed", 0),
    )
    # POGEMA 1.3 checks positions against `size` (as the SRMT code does, use the larger side).
    rows = [r for r in sc["grid"].split("\n") if r.strip()]
    kw["size"] = max(len(rows), len(rows[0]))
    if sc.get("agents_xy"):
        kw["agents_xy"] = [tuple(p) for p in sc["agents_xy"]]
        kw["targets_xy"] = [tuple(p) for p in sc["targets_xy"]]
        kw["num_agents"] = len(sc["agents_xy"])
    else:
        kw["num_agents"] = sc["num_agents"]
    with contextlib.redirect_stdout(sys.stderr):
        env = pogema_v0(grid_config=GridConfig(**kw))
        env.reset()
    n = kw["num_agents"]
    rng = np.random.default_rng(0)
    steps = 0
    t0 = time.perf_counter()
    while time.perf_counter() - t0 < seconds:
        for _ in range(20):
            _, _, term, trunc, _ = env.step(rng.integers(0, 5, size=n).tolist())
            steps += 1
            if all(term) or all(trunc):
                env.reset()
    return steps * n / (time.perf_counter() - t0)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--scenario-dir", required=True)
    ap.add_argument("--seconds", type=float, default=3.0)
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args()
    for path in sorted(glob.glob(os.path.join(args.scenario_dir, "*.json"))):
        with open(path) as f:
            sc = json.load(f)
        name = os.path.splitext(os.path.basename(path))[0]
        v = measure(sc, args.seconds)
        if args.json:
            print(json.dumps({"scenario": name, "obs": "default", "agent_steps_per_s": v}))
        else:
            print(f"{name:40s} {v:12.0f} agent-steps/s")


if __name__ == "__main__":
    main()
