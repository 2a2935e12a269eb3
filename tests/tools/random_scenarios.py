#!/usr/bin/env python3
"""Writes random `srmt_env replay` scenarios (maps, agents, goals, actions) for cross-checks.

    tests/tools/random_scenarios.py --out DIR --count 200 --seed 1
"""
import argparse
import json
import os
import random
from collections import deque


def components(grid, rows, cols):
    label = [[-1] * cols for _ in range(rows)]
    comp = 0
    for r in range(rows):
        for c in range(cols):
            if grid[r][c] == "." and label[r][c] < 0:
                q = deque([(r, c)])
                label[r][c] = comp
                while q:
                    y, x = q.popleft()
                    for dy, dx in ((1, 0), (-1, 0), (0, 1), (0, -1)):
                        ny, nx = y + dy, x + dx
                        if 0 <= ny < rows and 0 <= nx < cols and grid[ny][nx] == "." \
                                and label[ny][nx] < 0:
                            label[ny][nx] = comp
                            q.append((ny, nx))
                comp += 1
    return label


def scenario(rng):
    rows, cols = rng.randint(2, 9), rng.randint(2, 9)
    density = rng.choice([0.0, 0.1, 0.2, 0.3])
    grid = [["#" if rng.random() < density else "." for _ in range(cols)] for _ in range(rows)]
    free = [(r, c) for r in range(rows) for c in range(cols) if grid[r][c] == "."]
    if len(free) < 2:
        return None
    label = components(grid, rows, cols)
    n = rng.randint(1, min(8, len(free)))
    starts = rng.sample(free, n)
    targets = []
    for s in starts:
        same = [p for p in free if label[p[0]][p[1]] == label[s[0]][s[1]]]
        targets.append(rng.choice(same))
    steps = rng.randint(1, 40)
    # Bias actions towards moves so that agents interact often.
    actions = [[rng.choice([0, 1, 2, 3, 4, 1, 2, 3, 4]) for _ in range(n)] for _ in range(steps)]
    return {
        "grid": "\n".join("".join(row) for row in grid),
        "agents_xy": [list(p) for p in starts],
        "targets_xy": [list(p) for p in targets],
        "collision_system": rng.choice(["priority", "block_both", "soft"]),
        "on_target": rng.choice(["finish", "nothing"]),
        "obs_radius": rng.randint(1, 4),
        "max_episode_steps": rng.randint(5, 40),
        "seed": rng.randint(0, 1000),
        "actions": actions,
    }


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--out", required=True)
    ap.add_argument("--count", type=int, default=100)
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args()
    rng = random.Random(args.seed)
    os.makedirs(args.out, exist_ok=True)
    i = 0
    while i < args.count:
        sc = scenario(rng)
        if sc is None:
            continue
        with open(os.path.join(args.out, f"scenario-{i:04d}.json"), "w") as f:
            json.dump(sc, f)
        i += 1


if __name__ == "__main__":
    main()
