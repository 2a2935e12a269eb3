#!/usr/bin/env python3
"""Prints numpy Generator streams for tests/util/numpy_random_test.cpp, as JSON Lines.

One line per seed: {"seed": S, "ops": [...]}, the ops applied in order to one
np.random.default_rng(S), so that the 32-bit buffer PCG64 keeps between calls is carried
across ops as in POGEMA (placement shuffles, then per-agent seeds, then goal choices):
  ["raw", k, [u64 ...]]                 bit_generator.random_raw(k)
  ["integers", low, high, k, [i64 ...]] integers(low, high, size=k) (default dtype int64)
  ["shuffle", n, [perm ...]]            shuffle(list(range(n)))
  ["choice", pop, k, [idx ...]]         choice over a population of pop (x, y) tuples, size k,
                                        reported as the index of each picked row
Usage: numpy_streams.py [--seeds N]
"""
import argparse
import json
import sys

import numpy as np


def ops_for(rng, seed):
    ops = []
    bounds = [1, 2, 3, 5, 7, 10, 100, 1000, 65536, 2**31 - 1, 2**32 - 1, 2**32, 2**32 + 1,
              2**40 + 7, 2**62 + 3, 2**63 - 1]
    ops.append(["raw", 3, [int(v) for v in rng.bit_generator.random_raw(3)]])
    for i, b in enumerate(bounds):
        low = -5 if i % 3 == 1 and b < 2**62 else 0
        k = 1 + (seed + i) % 4
        ops.append(["integers", low, b, k, [int(v) for v in rng.integers(low, b, size=k)]])
        if i % 4 == 0:
            n = [1, 2, 3, 10, 57, 400][(seed + i) % 6]
            x = list(range(n))
            rng.shuffle(x)
            ops.append(["shuffle", n, x])
    # POGEMA's lifelong pattern: int32 seeds for per-agent generators, goals by choice.
    ops.append(["integers", 0, int(np.iinfo(np.int32).max), 5,
                [int(v) for v in rng.integers(np.iinfo(np.int32).max, size=5)]])
    pop = [(r, c) for r in range(7) for c in range(9) if (r * 9 + c) % 5 != 0]
    arr = np.array(pop)
    picks = []
    for _ in range(6):
        row = rng.choice(pop, 1)[0]
        picks.append(int(np.flatnonzero((arr == row).all(axis=1))[0]))
    ops.append(["choice", len(pop), 6, picks])
    ops.append(["raw", 2, [int(v) for v in rng.bit_generator.random_raw(2)]])
    return ops


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--seeds", type=int, default=200)
    args = ap.parse_args()
    seeds = list(range(args.seeds)) + [2**31 - 2, 2**31 - 1, 2**32 - 1, 2**32, 2**32 + 17,
                                       2**40 + 3, 2**63 - 25, 2**64 - 1]
    for s in seeds:
        rng = np.random.default_rng(s)
        print(json.dumps({"seed": s, "numpy": np.__version__, "ops": ops_for(rng, s)},
                         separators=(",", ":")))


if __name__ == "__main__":
    sys.exit(main())
