#!/usr/bin/env python3
"""Checks that the libraries of a source tree point down only.

Layers: common (and idl) < env_server < actor, learner; actor and learner never link each other;
executables (the programs), the Python package's module (python/), tests and benchmarks sit on
top and may link anything. A library is of its folder's layer whatever its name: a library
that needs both actor and learner has no layer (the program joins the two). Two checks:
  - targets: configures the tree (cmake, with dump_targets.cmake injected) and reads every
    target's own links (LINK_LIBRARIES and INTERFACE_LINK_LIBRARIES);
  - sources: every #include "<folder>/..." of a library's source file names a folder of its
    layer or below (main.cpp files are programs);
  - cycles: the folders two levels down (common/rollout, learner/trainer, ...) whose library
    sources include each other, directly or around a circle, within a layer too.
Prints each violation and exits 1 when there is one.

    check_layering.py --source DIR [--work DIR] [--cmake-arg ARG ...]
"""
import argparse
import os
import re
import subprocess
import sys
import tempfile

RANK = {"common": 0, "idl": 0, "env_server": 1, "actor": 2, "learner": 2, "command": 3}
SIDEWAYS = {("actor", "learner"), ("learner", "actor")}
LIBRARY_FOLDERS = ("common", "env_server", "actor", "learner")


def layer_of(name, kind, folder):
    if kind == "EXECUTABLE":
        return "command"
    top = folder.split("/")[0] if folder else ""
    if top in ("tests", "bench", "python"):
        return "command"
    return top if top in RANK else None  # None: build support (srmt_warnings), not a layer


def allowed(src, dst):
    """May a target/file of layer `src` use one of layer `dst`?"""
    if dst is None or src == "command":
        return True
    if src is None:
        return False
    if (src, dst) in SIDEWAYS:
        return False
    return RANK[dst] <= RANK[src]


def link_names(field):
    names = []
    for item in field.split("|") if field else []:
        # $<LINK_ONLY:x> (a static library's private link), other generator expressions: the
        # target names inside them.
        names.extend(re.findall(r"[A-Za-z_][A-Za-z0-9_:.+-]*", item.replace("LINK_ONLY", " ")))
    return names


def check_targets(source, work, cmake_args):
    dump = os.path.join(work, "targets.tsv")
    here = os.path.dirname(os.path.abspath(__file__))
    cmd = ["cmake", "-S", source, "-B", os.path.join(work, "build"), "-G", "Ninja",
           "-DCMAKE_PROJECT_INCLUDE=" + os.path.join(here, "dump_targets.cmake"),
           "-DSRMT_LAYERING_DUMP=" + dump, *cmake_args]
    run = subprocess.run(cmd, capture_output=True, text=True)
    if run.returncode != 0 or not os.path.exists(dump):
        sys.stderr.write(run.stdout + run.stderr)
        sys.exit(f"check_layering: configuring {source} failed")
    targets = {}
    for line in open(dump):
        name, kind, folder, links = (line.rstrip("\n").split("\t") + [""])[:4]
        targets[name] = (kind, folder, link_names(links))
    bad, edges = [], 0
    for name, (kind, folder, links) in sorted(targets.items()):
        src = layer_of(name, kind, folder)
        for dep in sorted(set(links)):
            if dep not in targets or dep == name:
                continue  # a system package's target
            dkind, dfolder, _ = targets[dep]
            dst = layer_of(dep, dkind, dfolder)
            edges += 1
            if not allowed(src, dst):
                bad.append(f"target {name} ({src}, {folder}) links {dep} ({dst}, {dfolder})")
    return bad, len(targets), edges


def check_sources(source):
    bad, files = [], 0
    include = re.compile(r'^\s*#\s*include\s+"([A-Za-z_]+)/')
    for top in LIBRARY_FOLDERS:
        for root, _, names in os.walk(os.path.join(source, top)):
            for n in names:
                if not n.endswith((".cpp", ".hpp", ".h")) or n == "main.cpp" or n.endswith("_main.cpp"):
                    continue
                files += 1
                path = os.path.join(root, n)
                for lineno, line in enumerate(open(path, errors="replace"), 1):
                    m = include.match(line)
                    if m and m.group(1) in RANK and not allowed(top, m.group(1)):
                        bad.append(f"{os.path.relpath(path, source)}:{lineno}: {top} includes "
                                   f"{line.strip()[len('#include '):]}")
    return bad, files


def check_cycles(source):
    """Circles of includes between folders two levels down (common/rollout <-> common/transport)."""
    include = re.compile(r'^\s*#\s*include\s+"((?:common|env_server|actor|learner|idl)/[A-Za-z_]+)/')
    edges = {}
    for top in LIBRARY_FOLDERS:
        for root, _, names in os.walk(os.path.join(source, top)):
            parts = os.path.relpath(root, source).split(os.sep)
            folder = "/".join(parts[:2])
            for n in names:
                if not n.endswith((".cpp", ".hpp", ".h")) or n == "main.cpp" or n.endswith("_main.cpp"):
                    continue
                for line in open(os.path.join(root, n), errors="replace"):
                    m = include.match(line)
                    if m and m.group(1) != folder:
                        edges.setdefault(folder, set()).add(m.group(1))
    # Tarjan's strongly connected components; any with two or more folders is a circle.
    index, low, stack, on, circles, counter = {}, {}, [], set(), [], [0]

    def visit(v):
        index[v] = low[v] = counter[0]
        counter[0] += 1
        stack.append(v)
        on.add(v)
        for w in sorted(edges.get(v, ())):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            component = []
            while True:
                w = stack.pop()
                on.discard(w)
                component.append(w)
                if w == v:
                    break
            if len(component) > 1:
                circles.append(sorted(component))

    for v in sorted(edges):
        if v not in index:
            visit(v)
    return [f"include circle: {' <-> '.join(c)}" for c in circles]


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--source", required=True, help="the source tree (its CMakeLists.txt)")
    ap.add_argument("--work", help="folder for the configure run (default: a temporary one)")
    ap.add_argument("--cmake-arg", action="append", default=[], help="extra cmake -D argument")
    a = ap.parse_args()
    source = os.path.abspath(a.source)
    with tempfile.TemporaryDirectory(prefix="srmt-layering-") as tmp:
        work = a.work or tmp
        os.makedirs(work, exist_ok=True)
        target_bad, n_targets, n_edges = check_targets(source, work, a.cmake_arg)
    source_bad, n_files = check_sources(source)
    circles = check_cycles(source)
    for line in target_bad + source_bad + circles:
        print(line)
    print(f"layering: {n_targets} targets, {n_edges} links between them, {n_files} library "
          f"sources; {len(target_bad)} links and {len(source_bad)} includes against the layers, "
          f"{len(circles)} include circles")
    return 1 if target_bad or source_bad or circles else 0


if __name__ == "__main__":
    sys.exit(main())
