#!/usr/bin/env python3
"""Prints docs/lmapf.md's result tables (Markdown) from the committed result files, so that the
figures quoted there come from docs/results/lmapf and nowhere else.

    bench/lmapf_tables.py [RESULTS_DIR]     (default docs/results/lmapf)

Tables: average throughput per set (six-metrics.txt's first block), paired differences of our
SRMT and planner rows against six published methods (paired-differences.txt), six metrics.
"""
import os
import re
import sys

OURS = {"SRMT-BC": "SRMT-BC", "SRMT-FlwrPlan": "SRMT-FlwrPlan",
        "SRMT-FlwrPlan-T0.7": "SRMT-FlwrPlan, T = 0.7", "follower-planner": "follower-planner",
        "pibt": "pibt", "shortest-path": "shortest-path"}
SHOWN_PUBLISHED = ["RHCR", "Follower", "MATS-LP", "QMIX", "QPLEX", "MAMBA"]
VS = ["RHCR", "Follower", "MATS-LP", "QPLEX", "QMIX", "MAMBA"]
SETS = ["Random", "Mazes", "Warehouse", "MovingAI", "Puzzles", "Pathfinding"]
ORDER = ["SRMT-FlwrPlan-T0.7", "SRMT-FlwrPlan", "SRMT-BC", "pibt", "follower-planner"]
METRICS = ["Performance", "Coordination", "Scalability", "Out-of-Distribution", "Cooperation",
           "Pathfinding"]


def blocks(path):
    text = open(path).read()
    return text, text.split("\n\n")


def main():
    out = sys.argv[1] if len(sys.argv) > 1 else "docs/results/lmapf"
    six, _ = blocks(os.path.join(out, "six-metrics.txt"))
    lines = six.splitlines()
    # Throughput block: header "method Random ..." then rows until a blank line.
    i = next(k for k, l in enumerate(lines) if l.startswith("method") and "Random" in l)
    print("| method | " + " | ".join(SETS) + " |")
    print("|---" * (len(SETS) + 1) + "|")
    k = i + 1
    while k < len(lines) and lines[k].strip():
        parts = lines[k].split()
        name = parts[0]
        if name in OURS or name in SHOWN_PUBLISHED:
            cells = ["" if v == "-" else v for v in parts[1:]]
            print(f"| {OURS.get(name, name)} | " + " | ".join(cells) + " |")
        k += 1
    print()
    # Paired differences.
    _, pd_blocks = blocks(os.path.join(out, "paired-differences.txt"))
    table = {}
    for b in pd_blocks:
        head = b.strip().splitlines()
        if not head or " — " not in head[0]:
            continue
        s, m = head[0].split(" — ")
        rows = {}
        for l in head[2:]:
            mm = re.match(r"(\S+)\s+(\d+)\s+([+-][\d.]+ ± [\d.]+)", l)
            if mm:
                rows[mm.group(1)] = (int(mm.group(2)), mm.group(3))
        table[(m, s)] = rows
    print("| ours | set | " + " | ".join("vs " + v for v in VS) + " |")
    print("|---" * (len(VS) + 2) + "|")
    for m in ORDER:
        for s in SETS:
            rows = table.get((m, s))
            if not rows:
                continue
            full = max(n for n, _ in rows.values())
            cells = []
            for v in VS:
                if v not in rows:
                    cells.append("")
                    continue
                n, d = rows[v]
                cells.append(d if n == full else f"{d} ({n})")
            print(f"| {OURS[m]} | {s} | " + " | ".join(cells) + " |")
    print()
    # Six metrics.
    j = next(k for k, l in enumerate(lines) if l.startswith("Six metrics"))
    header = lines[j + 1].split()[1:]
    # Names with a dash split badly: re-split the header on two or more spaces.
    header = re.split(r"\s{2,}", lines[j + 1].strip())[1:]
    print("| method | " + " | ".join(METRICS) + " |")
    print("|---" * (len(METRICS) + 1) + "|")
    k = j + 2
    while k < len(lines) and lines[k].strip() and not lines[k].endswith(":") and ":" not in lines[k]:
        parts = lines[k].split()
        name, vals = parts[0], dict(zip(header, parts[1:]))
        if name in OURS or name in SHOWN_PUBLISHED:
            cells = ["" if vals.get(mt, "-") == "-" else vals[mt] for mt in METRICS]
            print(f"| {OURS.get(name, name)} | " + " | ".join(cells) + " |")
        k += 1


if __name__ == "__main__":
    main()
