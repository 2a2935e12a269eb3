#!/usr/bin/env python3
"""The Bottleneck sweep's table and figures across training seeds (deploy/paper-runs.sh).

Reads OUT/<reward>-<core>-s<seed>/eval.json (srmt_eval's per-length table) and summary.json
(srmt_train's), and prints, per (reward, core):
- "solved": k of n training seeds whose policy reaches CSR >= 0.95 at every training length
  (3..30), with the 95% Wilson interval of k/n;
- per length group, the mean across seeds of CSR, ISR and SoC with its 95% percentile-bootstrap
  interval, which stays within the seeds' range (a t-interval over 3 seeds of a [0, 1] metric
  runs far outside it).
The intervals come from srmt_fleet.stats, the C++ statistics every table of the project uses
(build it first: tests/run.sh or deploy/launch-local.sh; SRMT_BUILD_DIR picks the build).
Writes into --plots: summary.md (the same table), summary.json, and one SVG per reward and
metric with all cores on one chart (mean across seeds against corridor length, band = the
bootstrap interval; a linear and a logarithmic length axis side by side), as the paper draws
its Figures 3, 4, 7-9.

  deploy/paper_summary.py --out runs/paper --plots runs/paper/plots --runs sparse:srmt:42 ...
  deploy/paper_summary.py --out docs/results/bottleneck-seeds/runs --plots docs/results/bottleneck-seeds

Without --runs, every run folder under --out is read.
"""
import argparse
import json
import math
import os
import re
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, os.path.join(os.environ.get("SRMT_BUILD_DIR") or os.path.join(ROOT, "build",
                                                                                "release"),
                                "python"))
try:
    from srmt_fleet import stats
except ImportError as e:
    sys.exit(f"paper_summary.py: cannot import srmt_fleet ({e}); build it first "
             "(tests/run.sh or deploy/launch-local.sh), set SRMT_BUILD_DIR to another build, and "
             "run it with Debian's /usr/bin/python3 (python3-numpy)")

SOLVED_CSR = 0.95  # "solved": CSR >= this at every training length
SOLVED_RANGE = (3, 30)
CORE_ORDER = ["srmt", "rmt", "attention", "empty", "gru"]
COLOURS = {"srmt": "#d62728", "rmt": "#1f77b4", "attention": "#2ca02c", "empty": "#7f7f7f",
           "gru": "#ff7f0e"}
LABELS = {"srmt": "SRMT", "rmt": "RMT", "attention": "Attention", "empty": "Empty", "gru": "GRU"}
# Dashes tell apart lines that lie on one another (several cores at CSR 1.0 or 0.0).
DASHES = {"srmt": "", "rmt": "8 4", "attention": "2 3", "empty": "10 3 2 3", "gru": "4 4"}
WIDTHS = {"srmt": 3.2, "rmt": 2.6, "attention": 2.2, "empty": 1.8, "gru": 1.4}
METRICS = {"csr": "CSR (cooperative success rate)", "isr": "ISR (individual success rate)",
           "soc": "SoC (sum of costs)"}
RUN_RE = re.compile(r"^(?P<reward>[a-z_]+)-(?P<core>[a-z]+)-s(?P<seed>\d+)$")


def mean_interval(xs):
    """(mean, lo, hi) across the finite values: the 95% percentile-bootstrap interval
    (lo = hi = None for one value; all None for none)."""
    m = stats.bounded_mean(xs)
    if m.n == 0:
        return None, None, None
    if m.n == 1:
        return m.mean, None, None
    return m.mean, m.lo, m.hi


def solved(by_len):
    """Whether a seed's policy reaches SOLVED_CSR at every evaluated training length (None if
    it evaluated none of them)."""
    xs = [g["csr"] for x, g in by_len.items()
          if SOLVED_RANGE[0] <= x <= SOLVED_RANGE[1] and "csr" in g]
    return None if not xs else min(xs) >= SOLVED_CSR


def load_runs(out, wanted):
    """{(reward, core): {seed: (groups by length, summary)}} for the finished runs."""
    runs, missing = {}, []
    if wanted:
        names = [tuple(r.split(":")) for r in wanted]
    else:
        names = []
        for d in sorted(os.listdir(out)) if os.path.isdir(out) else []:
            m = RUN_RE.match(d)
            if m:
                names.append((m["reward"], m["core"], m["seed"]))
    for reward, core, seed in names:
        d = os.path.join(out, f"{reward}-{core}-s{seed}")
        try:
            with open(os.path.join(d, "eval.json")) as f:
                groups = json.load(f)
            if isinstance(groups, dict):  # {"context": ..., "groups": [...]}; older runs: a list
                groups = groups["groups"]
            with open(os.path.join(d, "summary.json")) as f:
                summ = json.load(f)
        except (OSError, ValueError):
            missing.append(f"{reward}/{core} seed {seed}")
            continue
        by_len = {int(g["x"]): g for g in groups}
        runs.setdefault((reward, core), {})[int(seed)] = (by_len, summ)
    return runs, missing


def group_value(by_len, metric, lo, hi):
    xs = [g[metric] for x, g in by_len.items() if lo <= x <= hi and metric in g]
    return sum(xs) / len(xs) if xs else None


COLUMNS = [("CSR 3..30", "csr", 3, 30), ("CSR 31..50", "csr", 31, 50),
           ("CSR 100..1000", "csr", 100, 1000), ("ISR 100..1000", "isr", 100, 1000),
           ("SoC L=1000", "soc", 1000, 1000)]


def fmt_interval(m, lo, hi, digits):
    if m is None:
        return "-"
    if lo is None:
        return f"{m:.{digits}f} (1 seed)"
    return f"{m:.{digits}f} [{lo:.{digits}f}, {hi:.{digits}f}]"


def fmt_solved(c):
    return "-" if c["n"] == 0 else f"{c['k']}/{c['n']} [{c['lo']:.2f}, {c['hi']:.2f}]"


def order(keys):
    rewards = []
    for r, _ in keys:
        if r not in rewards:
            rewards.append(r)
    return sorted(keys, key=lambda k: (rewards.index(k[0]),
                                       CORE_ORDER.index(k[1]) if k[1] in CORE_ORDER else 99, k[1]))


def table(runs):
    rows = []
    for key in order(runs.keys()):
        seeds = runs[key]
        row = {"reward": key[0], "core": key[1], "seeds": sorted(seeds)}
        sps = [s["agent_steps_per_s"] for _, s in seeds.values() if "agent_steps_per_s" in s]
        row["agent_steps_per_s"] = sum(sps) / len(sps) if sps else None
        flags = [solved(b) for _, (b, _s) in sorted(seeds.items())]
        c = stats.k_of_n([1.0 if f else 0.0 for f in flags if f is not None], 0.5)
        row["solved"] = {"k": c.k, "n": c.n, "lo": c.lo, "hi": c.hi, "per_seed": flags,
                         "rule": f"CSR >= {SOLVED_CSR} at every length "
                                 f"{SOLVED_RANGE[0]}..{SOLVED_RANGE[1]}; 95% Wilson interval"}
        for title, metric, lo, hi in COLUMNS:
            per_seed = [group_value(b, metric, lo, hi) for _, (b, _s) in sorted(seeds.items())]
            m, low, high = mean_interval(per_seed)
            row[title] = {"mean": m, "lo": low, "hi": high, "per_seed": per_seed}
        rows.append(row)
    return rows


def print_table(rows, stream, markdown=False):
    heads = ["run", "seeds", "steps/s", "solved 3..30"] + [c[0] for c in COLUMNS]
    lines = []
    for r in rows:
        cells = [f"{r['reward']}/{r['core']}", str(len(r["seeds"])),
                 f"{r['agent_steps_per_s']:.0f}" if r["agent_steps_per_s"] else "-",
                 fmt_solved(r["solved"])]
        for title, metric, _, _ in COLUMNS:
            c = r[title]
            cells.append(fmt_interval(c["mean"], c["lo"], c["hi"], 1 if metric == "soc" else 3))
        lines.append(cells)
    if markdown:
        stream.write("| " + " | ".join(heads) + " |\n|" + "---|" * len(heads) + "\n")
        for cells in lines:
            stream.write("| " + " | ".join(cells) + " |\n")
        return
    widths = [max(len(h), *(len(c[i]) for c in lines)) if lines else len(h)
              for i, h in enumerate(heads)]
    stream.write("  ".join(h.ljust(w) if i == 0 else h.rjust(w)
                           for i, (h, w) in enumerate(zip(heads, widths))) + "\n")
    for cells in lines:
        stream.write("  ".join(c.ljust(w) if i == 0 else c.rjust(w)
                               for i, (c, w) in enumerate(zip(cells, widths))) + "\n")


def print_solved(rows, stream):
    """Markdown: a row per reward, a column per core, each cell "k of n (the solved seeds)"."""
    cores = [c for c in CORE_ORDER if any(r["core"] == c for r in rows)]
    cores += sorted({r["core"] for r in rows} - set(cores))
    stream.write("| reward | " + " | ".join(LABELS.get(c, c) for c in cores) + " |\n|"
                 + "---|" * (len(cores) + 1) + "\n")
    for reward in dict.fromkeys(r["reward"] for r in rows):
        cells = []
        for c in cores:
            row = next((r for r in rows if r["reward"] == reward and r["core"] == c), None)
            if row is None or row["solved"]["n"] == 0:
                cells.append("-")
                continue
            good = [str(s) for s, f in zip(row["seeds"], row["solved"]["per_seed"]) if f]
            cells.append(f"{row['solved']['k']} of {row['solved']['n']}"
                         + (f" ({', '.join(good)})" if good else ""))
        stream.write(f"| {reward.replace('_', ' ')} | " + " | ".join(cells) + " |\n")


def curves(seeds, metric):
    """[(length, mean, lo, hi)] across seeds for the lengths every seed evaluated (lo, hi: the
    bootstrap interval, None for one seed)."""
    lengths = None
    for by_len, _ in seeds.values():
        ls = {x for x, g in by_len.items() if metric in g}
        lengths = ls if lengths is None else lengths & ls
    pts = []
    for x in sorted(lengths or []):
        pts.append((x, *mean_interval([b[x][metric] for b, _ in seeds.values()])))
    return pts


def esc(s):
    return s.replace("&", "&amp;").replace("<", "&lt;").replace(">", "&gt;")


def nice_ticks(lo, hi, n=5):
    if hi <= lo:
        return [lo]
    raw = (hi - lo) / n
    mag = 10 ** math.floor(math.log10(raw))
    step = min((s * mag for s in (1, 2, 2.5, 5, 10) if s * mag >= raw), default=raw)
    t = math.ceil(lo / step) * step
    out = []
    while t <= hi + 1e-9 * step:
        out.append(round(t, 10))
        t += step
    return out


def panel(series, x0, y0, w, h, log_x, ylo, yhi, yticks):
    """One chart panel (axes, grid, bands, lines) as SVG elements."""
    xs = [p[0] for _, pts in series for p in pts]
    xlo, xhi = min(xs), max(xs)
    tx = (lambda x: math.log10(x)) if log_x else (lambda x: float(x))
    a, b = tx(xlo), tx(xhi)
    fx = lambda x: x0 + (0.5 if b <= a else (tx(x) - a) / (b - a)) * w
    fy = lambda y: y0 + (1 - (y - ylo) / (yhi - ylo)) * h
    s = [f'<rect x="{x0}" y="{y0}" width="{w}" height="{h}" fill="none" stroke="#333"/>']
    for t in yticks:
        y = fy(t)
        s.append(f'<line x1="{x0}" y1="{y:.1f}" x2="{x0 + w}" y2="{y:.1f}" stroke="#ddd"/>')
        s.append(f'<text x="{x0 - 6}" y="{y + 4:.1f}" font-size="11" text-anchor="end">'
                 f'{t:g}</text>')
    if log_x:
        ticks = [t for t in (1, 2, 3, 5, 10, 20, 30, 50, 100, 200, 300, 500, 1000, 2000, 5000)
                 if xlo <= t <= xhi]
    else:
        ticks = nice_ticks(xlo, xhi)
    for t in ticks:
        x = fx(t)
        s.append(f'<line x1="{x:.1f}" y1="{y0}" x2="{x:.1f}" y2="{y0 + h}" stroke="#eee"/>')
        s.append(f'<text x="{x:.1f}" y="{y0 + h + 16}" font-size="11" text-anchor="middle">'
                 f'{t:g}</text>')
    axis = "corridor length L (log scale)" if log_x else "corridor length L"
    s.append(f'<text x="{x0 + w / 2}" y="{y0 + h + 36}" font-size="12" text-anchor="middle">'
             f'{axis}</text>')
    for core, pts in series:
        colour = COLOURS.get(core, "#000")
        band = [(x, hi) for x, _, lo, hi in pts if lo is not None]
        low = [(x, lo) for x, _, lo, hi in pts if lo is not None]
        if len(band) >= 2:
            poly = " ".join(f"{fx(x):.1f},{fy(min(max(y, ylo), yhi)):.1f}"
                            for x, y in band + low[::-1])
            s.append(f'<polygon class="band" data-core="{core}" points="{poly}" fill="{colour}" '
                     f'fill-opacity="0.18" stroke="none"/>')
        line = " ".join(f"{fx(x):.1f},{fy(m):.1f}" for x, m, _, _ in pts)
        dash = DASHES.get(core, "")
        dash_attr = f' stroke-dasharray="{dash}"' if dash else ""
        s.append(f'<polyline class="mean" data-core="{core}" points="{line}" fill="none" '
                 f'stroke="{colour}" stroke-width="{WIDTHS.get(core, 1.8)}"{dash_attr}/>')
    return s


def render(reward, metric, per_core):
    """The SVG for one reward and metric: [(core, n_seeds, [(L, mean, lo, hi)])]."""
    series = [(core, pts) for core, _, pts in per_core if pts]
    if not series:
        return None
    ys = [v for _, pts in series for _, m, lo, hi in pts for v in (m, lo, hi) if v is not None]
    if metric in ("csr", "isr"):
        ylo, yhi = -0.04, 1.04  # lines at exactly 0 or 1 stay off the frame
        yticks = nice_ticks(0.0, 1.0)
    else:
        ylo, yhi = 0.0, max(ys) * 1.05 if max(ys) > 0 else 1.0
        yticks = nice_ticks(ylo, yhi)
    W, H, pw, ph, top, left, gap = 1120, 440, 380, 300, 50, 70, 80
    n_max = max(n for _, n, _ in per_core)
    title = (f"Bottleneck, {reward.replace('_', ' ')} reward: {METRICS[metric]}; "
             f"mean over training seeds, band = 95% bootstrap interval "
             f"({n_max} seed{'s' if n_max > 1 else ''})")
    s = [f'<svg xmlns="http://www.w3.org/2000/svg" width="{W}" height="{H}" '
         f'font-family="sans-serif">', f'<rect width="{W}" height="{H}" fill="white"/>',
         f'<text x="{W / 2}" y="24" font-size="15" text-anchor="middle">{esc(title)}</text>',
         f'<text x="18" y="{top + ph / 2}" font-size="12" text-anchor="middle" '
         f'transform="rotate(-90 18 {top + ph / 2})">{esc(METRICS[metric])}</text>']
    s += panel(series, left, top, pw, ph, False, ylo, yhi, yticks)
    s += panel(series, left + pw + gap, top, pw, ph, True, ylo, yhi, yticks)
    lx, ly = left + 2 * pw + gap + 24, top + 10
    for i, (core, n, pts) in enumerate(per_core):
        colour = COLOURS.get(core, "#000")
        y = ly + 22 * i
        dash = DASHES.get(core, "")
        dash_attr = f' stroke-dasharray="{dash}"' if dash else ""
        s.append(f'<line x1="{lx}" y1="{y}" x2="{lx + 30}" y2="{y}" stroke="{colour}" '
                 f'stroke-width="3"{dash_attr}/>')
        s.append(f'<text class="legend" x="{lx + 36}" y="{y + 4}" font-size="12">'
                 f'{esc(LABELS.get(core, core))} ({n})</text>')
    s.append("</svg>")
    return "\n".join(s) + "\n"


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--out", required=True, help="the sweep's folder of run folders")
    ap.add_argument("--plots", help="write summary.md, summary.json and SVGs here")
    ap.add_argument("--runs", nargs="*", default=[], help="reward:core:seed (default: all found)")
    a = ap.parse_args()
    runs, missing = load_runs(a.out, a.runs)
    rows = table(runs)
    print_table(rows, sys.stdout)
    if missing:
        print(f"not finished: {len(missing)} run(s): " + ", ".join(missing))
    if not a.plots or not runs:
        return 0
    os.makedirs(a.plots, exist_ok=True)
    with open(os.path.join(a.plots, "summary.md"), "w") as f:
        print_table(rows, f, markdown=True)
        f.write(f"\nSolved (CSR >= {SOLVED_CSR} at every length {SOLVED_RANGE[0]}.."
                f"{SOLVED_RANGE[1]}), k of n seeds and which:\n\n")
        print_solved(rows, f)
    with open(os.path.join(a.plots, "summary.json"), "w") as f:
        json.dump(rows, f, indent=1)
        f.write("\n")
    written = 0
    for reward in dict.fromkeys(r for r, _ in order(runs.keys())):
        for metric in METRICS:
            per_core = [(core, len(runs[(reward, core)]), curves(runs[(reward, core)], metric))
                        for r, core in order(runs.keys()) if r == reward]
            svg = render(reward, metric, per_core)
            if svg:
                with open(os.path.join(a.plots, f"{reward}-{metric}.svg"), "w") as f:
                    f.write(svg)
                written += 1
    print(f"plots: {written} SVG(s), summary.md and summary.json in {a.plots}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
