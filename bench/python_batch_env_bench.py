#!/usr/bin/env python3
"""srmt_fleet.BatchEnv stepped from Python against POGEMA stepped from Python, same run, same
episodes' kind: a pogema-benchmark Random map, 64 agents, on_target restart, soft collisions,
obs_radius 5, 256-step episodes, uniform random actions drawn with numpy for both.

Baseline: POGEMA's own lifelong env class (pogema.envs.PogemaLifeLong, what pogema_v0 builds
for on_target="restart", without pogema_v0's metric wrappers: the fastest way its users step
it), one env in one Python thread, reset every 256 steps. Ours: BatchEnv(num_envs=16,
num_threads=1) -- also one thread -- and with --threads too. Both count agent-steps per
second (env steps x 64); the ratio is ours / POGEMA's. POGEMA comes from a checkout (the
directory holding pogema/, e.g. fetched Cognitive-AI-Systems/pogema); it needs numpy and
pydantic in the interpreter that runs this script.

    PYTHONPATH=build/release/python python3 bench/python_batch_env_bench.py --pogema DIR
"""
import argparse
import importlib
import os
import sys
import time
import types

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "tests", "tools"))
import record_pogema_episodes as rec  # noqa: E402  (its gymnasium stub)
import srmt_fleet as sf  # noqa: E402

AGENTS, STEPS, RADIUS = 64, 256, 5


def load_pogema(checkout):
    pkg_dir = os.path.join(os.path.abspath(checkout), "pogema")
    rec.install_gymnasium_stub()
    pkg = types.ModuleType("pogema")
    pkg.__path__ = [pkg_dir]
    sys.modules["pogema"] = pkg
    grid_config = importlib.import_module("pogema.grid_config")
    pkg.GridConfig = grid_config.GridConfig
    return grid_config.GridConfig, importlib.import_module("pogema.envs")


def pogema_rate(checkout, grid, seconds):
    GridConfig, envs = load_pogema(checkout)
    rng = np.random.default_rng(0)
    steps, seed, t0 = 0, 0, time.perf_counter()
    while time.perf_counter() - t0 < seconds:
        cfg = GridConfig(map=grid, num_agents=AGENTS, seed=seed, on_target="restart",
                         collision_system="soft", obs_radius=RADIUS, max_episode_steps=STEPS)
        env = envs.PogemaLifeLong(grid_config=cfg)
        env.reset(seed=seed)
        for _ in range(STEPS):
            env.step(rng.integers(0, 5, size=AGENTS).tolist())
            steps += 1
        seed += 1
    return steps * AGENTS / (time.perf_counter() - t0)


def ours_rate(grid, envs, threads, seconds):
    cfg = sf.GridConfig(num_agents=AGENTS, on_target="restart", collision_system="soft",
                        obs_radius=RADIUS, max_episode_steps=STEPS)
    env = sf.BatchEnv(grid, cfg, num_envs=envs, num_threads=threads, seed=0)
    env.reset()
    rng = np.random.default_rng(0)
    steps, t0 = 0, time.perf_counter()
    while time.perf_counter() - t0 < seconds:
        env.step(rng.integers(0, 5, size=(envs, AGENTS), dtype=np.int32))
        steps += 1
    return steps * envs * AGENTS / (time.perf_counter() - t0)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--pogema", required=True, help="a POGEMA checkout (holds pogema/)")
    ap.add_argument("--map", default="validation-random-seed-000")
    ap.add_argument("--envs", type=int, default=16)
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--seconds", type=float, default=10.0, help="per measurement")
    ap.add_argument("--rounds", type=int, default=3)
    a = ap.parse_args()
    grid = sf.benchmark_map(a.map)
    print(f"map {a.map}, {AGENTS} agents, restart, soft, obs_radius {RADIUS}, {STEPS}-step episodes")
    rows = []
    for r in range(a.rounds):
        p = pogema_rate(a.pogema, grid, a.seconds)
        o1 = ours_rate(grid, a.envs, 1, a.seconds)
        ot = ours_rate(grid, a.envs, a.threads, a.seconds)
        rows.append((p, o1, ot))
        print(f"round {r + 1}: POGEMA {p:,.0f} agent-steps/s | BatchEnv x{a.envs}, 1 thread "
              f"{o1:,.0f} ({o1 / p:.1f}x) | {a.threads} threads {ot:,.0f} ({ot / p:.1f}x)")
    med = np.median(np.array(rows), axis=0)
    print(f"median of {a.rounds}: POGEMA {med[0]:,.0f}; BatchEnv 1 thread {med[1]:,.0f} "
          f"= {med[1] / med[0]:.1f}x; {a.threads} threads {med[2]:,.0f} = {med[2] / med[0]:.1f}x")


if __name__ == "__main__":
    main()
