#!/usr/bin/env python3
"""Prints docs/lmapf.md's result tables (Markdown) from the committed result files, so that the
figures quoted there come from docs/results/lmapf and nowhere else.

    bench/lmapf_tables.py [RESULTS_DIR]     (default docs/results/lmapf; docs/results/lmapf-shield:
                                             the CS-PIBT-shielded SRMT beside PIBT)
    bench/lmapf_tables.py --versus METHOD [--against A B ...] [RESULTS_DIR]
        one of ours against published methods: a row per published method, a column per set
        (the README's table)

Tables: average throughput per set with its 95% interval over instances (six-metrics.txt's first
block), paired differences of our SRMT and planner rows against six published methods
(paired-differences.txt), six metrics. The intervals are the C++ statistics module's
(env_server/eval/stats.hpp), written by `srmt_env lmapf --summarize`.
"""
import os
import re
import sys

OURS = {"SRMT-BC": "SRMT-BC", "SRMT-FlwrPlan": "SRMT-FlwrPlan",
        "SRMT-FlwrPlan-T0.7": "SRMT-FlwrPlan, T = 0.7", "follower-planner": "follower-planner",
        "pibt": "pibt", "shortest-path": "shortest-path",
        "SRMT-FlwrPlan-CS-PIBT": "SRMT-FlwrPlan, CS-PIBT shield"}
SHOWN_PUBLISHED = ["RHCR", "Follower", "MATS-LP", "QMIX", "QPLEX", "MAMBA"]
VS = ["RHCR", "Follower", "MATS-LP", "QPLEX", "QMIX", "MAMBA"]
SETS = ["Random", "Mazes", "Warehouse", "MovingAI", "Puzzles", "Pathfinding"]
ORDER = ["SRMT-FlwrPlan-CS-PIBT", "SRMT-FlwrPlan-T0.7", "SRMT-FlwrPlan", "SRMT-BC", "pibt", "follower-planner"]
METRICS = ["Performance", "Coordination", "Scalability", "Out-of-Distribution", "Cooperation",
           "Pathfinding"]


def blocks(path):
    text = open(path).read()
    return text, text.split("\n\n")


def paired(out):
    """{(ours, set): {published: (n, "mean ± ci")}} from paired-differences.txt."""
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
    return table


def versus(out, method, against):
    table = paired(out)
    print("| vs | " + " | ".join(SETS[:-1] + ["Pathfinding (steps)"]) + " |")
    print("|---" * (len(SETS) + 1) + "|")
    for v in against:
        cells = []
        for s in SETS:
            rows = table.get((method, s), {})
            cells.append(rows[v][1] if v in rows else "")
        print(f"| {v} | " + " | ".join(cells) + " |")


def main():
    args = sys.argv[1:]
    if args and args[0] == "--versus":
        method, rest = args[1], args[2:]
        against = ["Follower", "QPLEX"]
        if rest and rest[0] == "--against":
            rest = rest[1:]
            against = []
            while rest and not os.path.isdir(rest[0]):
                against.append(rest.pop(0))
        versus(rest[0] if rest else "docs/results/lmapf", method, against)
        return
    out = args[0] if args else "docs/results/lmapf"
    six, _ = blocks(os.path.join(out, "six-metrics.txt"))
    lines = six.splitlines()
    # Throughput block: header "method Random ..." then rows until a blank line.
    i = next(k for k, l in enumerate(lines) if l.startswith("method") and "Random" in l)
    print("| method | " + " | ".join(SETS) + " |")
    print("|---" * (len(SETS) + 1) + "|")
    k = i + 1
    while k < len(lines) and lines[k].strip():
        # Cells ("1.367 ± 0.045") are separated by two or more spaces.
        parts = re.split(r"\s{2,}", lines[k].strip())
        name = parts[0]
        if name in OURS or name in SHOWN_PUBLISHED:
            cells = ["" if v == "-" else v for v in parts[1:]]
            print(f"| {OURS.get(name, name)} | " + " | ".join(cells) + " |")
        k += 1
    print()
    # Paired differences.
    table = paired(out)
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
