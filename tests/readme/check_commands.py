#!/usr/bin/env python3
"""The README's commands, checked against what the repository builds.

Every shell block of README.md is read as a user would type it (continuation lines joined,
`&&`, `;` and `|` separating commands). For each command that runs one of the project's
programs (build/release/... binaries, deploy/*.sh, bench/*.sh, tests/run.sh) the program
must exist, every --flag given to it must be one the program knows (its --help for binaries,
subcommands included; its own text for scripts), and every repository file named as an
argument (configs, profiles, maps, scripts) must exist. Exit status 1 with one line per
problem; 0 when all hold.

A block's plain assignments (`M=build/release/learner/monitor/srmt_monitor`) are substituted
into its later commands (`$M --http 8080`), and so are its bash arrays, over as many lines as
they take (`CFG=(--config deploy/configs/x.yaml\n --set a=b)`, then `"${CFG[@]}"`): their
flags are checked against the program that gets them. A script's flags are its `case` labels (`--name)`) or argparse options; `sbatch ...
deploy/slurm-fleet.sbatch ARGS` checks ARGS against deploy/launch-fleet.sh, which gets them.

With --launcher SCRIPT, every program a document runs from build/release (benchmarks too, but
not tests/) must be among the targets SCRIPT builds (`--target a b ...`, a program's target being
its name): the README's programs exist after deploy/launch-local.sh alone.

Usage: check_commands.py --repo SRC --build BUILD_DIR [--doc README.md ...] [--allow-none]
                         [--launcher deploy/launch-local.sh]
  --allow-none: a document without any of the project's commands is no error (the README
  must have some: the parser reading none means it no longer reads the README)
"""
import argparse
import os
import re
import shlex
import subprocess
import sys

REPO_DIRS = ("deploy/", "data/", "docs/", "tests/", "bench/", "common/", "actor/", "learner/",
             "env_server/", "idl/")


def shell_blocks(text):
    blocks, inside, lang, lines = [], False, "", []
    for line in text.splitlines():
        m = re.match(r"^\s*```(\w*)\s*$", line)
        if m and not inside:
            inside, lang, lines = True, m.group(1), []
        elif m and inside:
            if lang in ("sh", "bash", "shell", "console"):
                blocks.append(lines)
            inside = False
        elif inside:
            lines.append(line)
    return blocks


def open_array(text):
    """Whether text ends inside a bash array assignment NAME=( ... not yet closed."""
    m = re.search(r"(?:^|[\s;&|])[A-Za-z_][A-Za-z0-9_]*=\(([^()]*)$", text)
    return m is not None


def commands(block):
    joined, buf = [], ""
    for line in block:
        line = re.sub(r"(^|\s)#.*$", "", line.rstrip())  # comments
        if line.startswith("$ "):
            line = line[2:]
        if line.endswith("\\"):
            buf += line[:-1] + " "
            continue
        if open_array(buf + line):  # NAME=( over several lines: read on to its )
            buf += line + " "
            continue
        buf += line
        if buf.strip():
            joined.append(buf.strip())
        buf = ""
    return joined


def split_commands(line):
    """Splits a shell line at unquoted &&, ||, ;, | and & into word lists (None: unparsable)."""
    lexer = shlex.shlex(line, posix=True, punctuation_chars=";&|")
    lexer.whitespace_split = True
    try:
        tokens = list(lexer)
    except ValueError:
        return None
    out, cur = [], []
    for t in tokens:
        if t and set(t) <= set(";&|"):
            if cur:
                out.append(cur)
            cur = []
        else:
            cur.append(t)
    if cur:
        out.append(cur)
    return out


def script_flags(path):
    """The flags a script takes: its case labels (`--name)`, `--a|--b)`) and, for Python,
    its add_argument calls; as one text for the flag search."""
    text = open(path, encoding="utf-8", errors="replace").read()
    flags = set()
    for m in re.finditer(r"^\s*((?:-[\w-]+\|)*-[\w-]+)\)", text, re.M):
        flags.update(m.group(1).split("|"))
    flags.update(re.findall(r"add_argument\(\s*[\"'](--[\w-]+)", text))
    return " ".join(sorted(flags))


class Checker:
    def __init__(self, repo, build):
        self.repo, self.build = repo, build
        self.help_cache = {}
        self.problems = []
        self.checked = 0
        self.built = set()  # programs run from build/release

    def resolve(self, program):
        if program.startswith("build/release/"):
            return os.path.join(self.build, program[len("build/release/"):])
        return os.path.join(self.repo, program)

    def help_text(self, path, sub):
        key = (path, sub)
        if key not in self.help_cache:
            argv = [path] + ([sub] if sub else []) + ["--help"]
            try:
                r = subprocess.run(argv, capture_output=True, text=True, timeout=30)
                self.help_cache[key] = (r.returncode, r.stdout + r.stderr)
            except OSError as e:
                self.help_cache[key] = (1, str(e))
        return self.help_cache[key]

    def check_line(self, line, where, variables, arrays):
        # NAME=(words) at the start: an array for later commands ("${NAME[@]}").
        m = re.match(r"^([A-Za-z_][A-Za-z0-9_]*)=\(([^()]*)\)\s*(?:;\s*(.*))?$", line)
        if m:
            words = m.group(2)
            for name, value in variables.items():
                words = re.sub(r"\$\{?" + name + r"\b\}?", value, words)
            arrays[m.group(1)] = words
            if not m.group(3):
                return
            line = m.group(3)
        for name, words in arrays.items():
            line = re.sub(r"\"?\$\{" + name + r"\[@\]\}\"?", lambda _: words, line)
        for name, value in variables.items():
            line = re.sub(r"\$\{?" + name + r"\b\}?", value, line)
        commands = split_commands(line)
        if commands is None:
            self.problems.append(f"{where}: cannot be read as a shell command")
            return
        for words in commands:
            if len(words) == 1 and re.match(r"^[A-Za-z_][A-Za-z0-9_]*=\S+$", words[0]):
                name, value = words[0].split("=", 1)  # VAR=value alone: for later commands
                variables[name] = value
                continue
            self.check(words, where)

    def check(self, words, where):
        # Leading VAR=value assignments and wrappers.
        while words and (re.match(r"^[A-Za-z_][A-Za-z0-9_]*=", words[0]) or
                         words[0] in ("sudo", "nice", "time", "setsid", "nohup", "env")):
            words = words[1:]
        if not words:
            return
        if words[0] == "sbatch":  # sbatch [options] SCRIPT ARGS: the script's own arguments
            scripts = [i for i, w in enumerate(words) if w.endswith(".sbatch")]
            if not scripts:
                return
            words = words[scripts[0]:]
            if not os.path.isfile(os.path.join(self.repo, words[0])):
                self.problems.append(f"{where}: {words[0]}: no such script")
                return
            # deploy/slurm-fleet.sbatch hands its arguments to deploy/launch-fleet.sh.
            words = ["deploy/launch-fleet.sh", "HOSTS"] + words[1:]
        program = words[0]
        if not (program.startswith("build/release/") or
                re.match(r"^(deploy|bench|tests)/[\w./-]+\.(sh|py)$", program)):
            return
        self.checked += 1
        if program.startswith("build/release/") and not program.startswith("build/release/tests/"):
            self.built.add(os.path.basename(program))
        path = self.resolve(program)
        if not os.path.isfile(path):
            self.problems.append(f"{where}: {program}: no such program")
            return
        args = words[1:]
        script = not program.startswith("build/release/")
        if script:
            text = script_flags(path)
        else:
            sub = args[0] if args and re.match(r"^[a-z][a-z-]*$", args[0]) else None
            rc, text = self.help_text(path, sub)
            if sub and rc != 0:
                sub = None
                rc, text = self.help_text(path, None)
            if rc != 0:
                self.problems.append(f"{where}: {program} --help failed")
                return
        for a in args:
            if a.startswith("--") and not any(c.isspace() for c in a):  # "--x y": a quoted value
                flag = a.split("=", 1)[0]
                if flag == "--":
                    break
                if not re.search(re.escape(flag) + r"(?![\w-])", text):
                    self.problems.append(f"{where}: {program}: unknown flag {flag}")
            elif a.startswith(REPO_DIRS) and not any(ch in a for ch in "*?<>$"):
                if not os.path.exists(os.path.join(self.repo, a)) and not a.startswith("docs/results"):
                    self.problems.append(f"{where}: {program}: {a} does not exist")


def main():
    p = argparse.ArgumentParser()
    p.add_argument("--repo", required=True)
    p.add_argument("--build", required=True)
    p.add_argument("--doc", nargs="+", default=["README.md"])
    p.add_argument("--allow-none", action="store_true")
    p.add_argument("--launcher")
    o = p.parse_args()
    targets = None
    if o.launcher:
        text = open(os.path.join(o.repo, o.launcher), encoding="utf-8").read()
        m = re.search(r"--target((?:[ \t]+[\w-]+|[ \t]*\\\n)+)", text)
        targets = set(re.findall(r"[\w-]+", m.group(1))) if m else set()
    failed = False
    for name in o.doc:
        checker = Checker(o.repo, o.build)
        text = open(os.path.join(o.repo, name), encoding="utf-8").read()
        for i, block in enumerate(shell_blocks(text)):
            variables, arrays = {}, {}
            for c in commands(block):
                checker.check_line(c, f"{name} block {i + 1}: `{c[:60]}`", variables, arrays)
        if targets is not None:
            for b in sorted(checker.built):
                if b not in targets:
                    checker.problems.append(f"{name}: runs {b}, which {o.launcher} does not build")
        for problem in checker.problems:
            print(problem)
        print(f"{name}: {checker.checked} commands of the project checked, "
              f"{len(checker.problems)} problem(s)")
        if checker.checked == 0 and not o.allow_none:
            print(f"{name}: no command of the project found: the parser no longer reads it")
            failed = True
        failed |= bool(checker.problems)
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
