#!/usr/bin/env python3
"""Replays an `srmt_env replay` scenario in POGEMA and prints the same JSON Lines.

A developer tool for comparing our environment with POGEMA (not run by CI: POGEMA is not a
Debian package). Put a POGEMA checkout and its dependencies on PYTHONPATH, then:

    tests/tools/pogema_replay.py --scenario S.json > pogema.jsonl
    build/release/env_server/cli/srmt_env replay --scenario S.json > ours.jsonl
    diff pogema.jsonl ours.jsonl

Only single-goal scenarios can be compared exactly (POGEMA draws lifelong goals with numpy).
"""
import argparse
import contextlib
import json
import sys

from pogema import GridConfig, pogema_v0


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--scenario", required=True)
    ap.add_argument("--observations", action="store_true")
    args = ap.parse_args()
    with open(args.scenario) as f:
        sc = json.load(f)
    r = sc.get("obs_radius", 5)
    cfg = GridConfig(
        map=sc["grid"],
        agents_xy=[tuple(p) for p in sc["agents_xy"]],
        targets_xy=[tuple(p) for p in sc["targets_xy"]],
        num_agents=len(sc["agents_xy"]),
        collision_system=sc.get("collision_system", "priority"),
        on_target=sc.get("on_target", "finish"),
        obs_radius=r,
        max_episode_steps=sc.get("max_episode_steps", 64),
        seed=sc.get("seed", 0),
    )
    # Some POGEMA forks print diagnostics on stdout; keep stdout for the JSON Lines.
    with contextlib.redirect_stdout(sys.stderr):
        env = pogema_v0(grid_config=cfg)
        obs, _ = env.reset(seed=sc.get("seed", 0))
    n = len(sc["agents_xy"])

    def grid():
        return env.unwrapped.grid

    def emit(t, rewards, terminated, truncated, obs):
        g = grid()
        out = {
            "t": t,
            "positions": [[int(x) - r, int(y) - r] for x, y in g.positions_xy],
            "targets": [[int(x) - r, int(y) - r] for x, y in g.finishes_xy],
            "active": [bool(a) for a in g.is_active.values()] if isinstance(g.is_active, dict)
            else [bool(a) for a in g.is_active],
            "rewards": [float(v) for v in rewards],
            "terminated": [bool(v) for v in terminated],
            "truncated": [bool(v) for v in truncated],
        }
        if args.observations:
            out["obs"] = [o.astype(int).tolist() for o in obs]
        print(json.dumps(out, separators=(",", ":")))

    emit(0, [0.0] * n, [False] * n, [False] * n, obs)
    for t, actions in enumerate(sc.get("actions", []), start=1):
        with contextlib.redirect_stdout(sys.stderr):
            obs, rewards, terminated, truncated, _ = env.step(list(actions))
        emit(t, rewards, terminated, truncated, obs)
        if all(terminated) or all(truncated):
            break


if __name__ == "__main__":
    sys.exit(main())
