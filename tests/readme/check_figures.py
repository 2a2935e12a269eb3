#!/usr/bin/env python3
"""The documents' result tables against the committed result files they quote.

A Markdown table that reports results is preceded (within the 8 lines above it) by a marker
naming its source:

    <!-- rows: docs/results/bottleneck-short/seeds.md -->
    <!-- rows: bench/lmapf_tables.py --versus SRMT-FlwrPlan-T0.7 -->
    <!-- rows: deploy/paper_summary.py --out docs/results/bottleneck-seeds/runs -->

A file source is read as it is; a bench/ or deploy/ Python script is run from the repository
root (deploy/paper_summary.py with --plots into a temporary folder, its summary.md being the
source), so the figures come from the committed per-run and per-instance files, not from a
copy. Every row of the table but its header and rule must be a line of the source. Exit
status 1 with one line per row that is not; 0 when all hold. A document with no marker is
fine; a marker with no table below it, or a source that fails, is an error.

Usage: check_figures.py --repo SRC [--python PY] --doc README.md docs/lmapf.md ...
"""
import argparse
import os
import re
import shlex
import subprocess
import sys
import tempfile

MARKER = re.compile(r"^\s*<!--\s*rows:\s*(.+?)\s*-->\s*$")


def source_lines(repo, spec, python, cache):
    if spec in cache:
        return cache[spec]
    words = shlex.split(spec)
    if len(words) == 1 and not words[0].endswith(".py"):
        with open(os.path.join(repo, words[0]), encoding="utf-8") as f:
            text = f.read()
    elif re.match(r"^(bench|deploy)/[\w./-]+\.py$", words[0]):
        with tempfile.TemporaryDirectory() as tmp:
            argv = [python, os.path.join(repo, words[0])] + words[1:]
            if words[0] == "deploy/paper_summary.py":
                argv += ["--plots", tmp]
            r = subprocess.run(argv, cwd=repo, capture_output=True, text=True, timeout=120)
            if r.returncode != 0:
                raise RuntimeError(f"`{spec}` failed: {(r.stderr or r.stdout).strip()[-300:]}")
            text = r.stdout
            if words[0] == "deploy/paper_summary.py":
                with open(os.path.join(tmp, "summary.md"), encoding="utf-8") as f:
                    text = f.read()
    else:
        raise RuntimeError(f"`{spec}`: neither a file nor a bench/ or deploy/ Python script")
    cache[spec] = {l.strip() for l in text.splitlines() if l.strip()}
    return cache[spec]


def tables(lines):
    """[(marker spec, marker line number, [(line number, row)])] of the marked tables."""
    out = []
    for i, line in enumerate(lines):
        m = MARKER.match(line)
        if not m:
            continue
        j = i + 1
        while j < len(lines) and j <= i + 8 and not lines[j].startswith("|"):
            j += 1
        rows = []
        while j < len(lines) and lines[j].startswith("|"):
            rows.append((j + 1, lines[j].strip()))
            j += 1
        out.append((m.group(1), i + 1, rows))
    return out


def main():
    p = argparse.ArgumentParser()
    p.add_argument("--repo", required=True)
    p.add_argument("--python", default=sys.executable)
    p.add_argument("--doc", nargs="+", required=True)
    o = p.parse_args()
    problems, checked, cache = [], 0, {}
    for name in o.doc:
        with open(os.path.join(o.repo, name), encoding="utf-8") as f:
            lines = f.read().splitlines()
        for spec, at, rows in tables(lines):
            if len(rows) < 3:
                problems.append(f"{name}:{at}: marker `{spec}` has no table below it")
                continue
            try:
                src = source_lines(o.repo, spec, o.python, cache)
            except (OSError, RuntimeError, subprocess.TimeoutExpired) as e:
                problems.append(f"{name}:{at}: {e}")
                continue
            for n, row in rows[2:]:  # header and rule are the document's own
                checked += 1
                if row not in src:
                    problems.append(f"{name}:{n}: not in `{spec}`: {row[:100]}")
    for problem in problems:
        print(problem)
    print(f"{checked} quoted result rows checked against their sources, {len(problems)} problem(s)")
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
