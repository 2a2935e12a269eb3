#!/usr/bin/env python3
"""Cross-checks `srmt_env replay` against POGEMA 2.0's own envs.py on random scenarios.

A developer tool, not run by CI (POGEMA needs gymnasium and pydantic 2, which are not Debian
packages). It runs POGEMA's envs.py, grid.py, generator.py and wrappers from a checkout of
Cognitive-AI-Systems/pogema against minimal stand-ins for gymnasium and GridConfig, with PR #51's
occupancy fix applied, and compares every line (positions, targets, active, rewards, flags, the
default observation) and the final metrics with srmt_env. Needs numpy (Debian python3-numpy).

    tests/env/pogema_crosscheck.py --pogema ~/src/pogema \
        --srmt-env build/release/env_server/cli/srmt_env --seed 7 --trials 1500
"""
import argparse
import json
import os
import random
import subprocess
import sys
import tempfile

# Just what POGEMA's modules touch of gymnasium.
GYMNASIUM_STUB = '''\
import types
class Env:
    @property
    def unwrapped(self): return self
class Wrapper:
    def __init__(self, env): self.env = env
    @property
    def unwrapped(self): return self.env.unwrapped
class _Box:
    def __init__(self, low=None, high=None, shape=None, dtype=None): self.shape = shape
class _Discrete:
    def __init__(self, n): self.n = n
class _Dict(dict):
    def __init__(self, **kw): super().__init__(**kw)
spaces = types.SimpleNamespace(Box=_Box, Discrete=_Discrete, Dict=_Dict)
class _ResetNeeded(Exception): pass
error = types.SimpleNamespace(ResetNeeded=_ResetNeeded)
import sys
sys.modules['gymnasium.error'] = error
sys.modules['gymnasium.spaces'] = spaces
'''

# GridConfig as plain attributes (POGEMA's pydantic model needs pydantic 2).
GRID_CONFIG_STUB = '''\
class GridConfig:
    MOVES = [[0, 0], [-1, 0], [1, 0], [0, -1], [0, 1]]
    FREE = 0
    OBSTACLE = 1
    empty_outside = True
    def __init__(self, **kw):
        self.on_target = 'finish'; self.seed = None; self.density = 0.3; self.obs_radius = 5
        self.agents_xy = None; self.targets_xy = None; self.num_agents = None
        self.possible_agents_xy = None; self.possible_targets_xy = None
        self.collision_system = 'priority'; self.persistent = False; self.observation_type = 'default'
        self.map = None; self.map_name = None; self.max_episode_steps = 64
        for k, v in kw.items(): setattr(self, k, v)
        if self.map is not None: self.height = len(self.map); self.width = len(self.map[0]); self.size = max(self.height, self.width)
        if self.num_agents is None: self.num_agents = len(self.agents_xy) if self.agents_xy else 1
'''

POGEMA_MODULES = ['envs.py', 'grid.py', 'generator.py', 'wrappers/base.py', 'wrappers/metrics.py',
                  'wrappers/multi_time_limit.py']


def build_reference(pogema_checkout, root):
    os.makedirs(os.path.join(root, 'gymnasium'))
    os.makedirs(os.path.join(root, 'pogema', 'wrappers'))
    with open(os.path.join(root, 'gymnasium', '__init__.py'), 'w') as f:
        f.write(GYMNASIUM_STUB)
    files = {
        'pogema/__init__.py': 'from pogema.grid_config import GridConfig\n',
        'pogema/grid_config.py': GRID_CONFIG_STUB,
        'pogema/grid_registry.py': 'def in_registry(name): return False\n'
                                   'def get_grid(name): raise KeyError(name)\n',
        'pogema/utils.py': 'def render_grid(*a, **k): pass\n',
        'pogema/wrappers/__init__.py': '',
        'pogema/wrappers/animation.py': 'from pogema.wrappers.base import PogemaWrapper\n'
                                        'class AnimationWrapper(PogemaWrapper):\n    pass\n',
    }
    for name, text in files.items():
        with open(os.path.join(root, name), 'w') as f:
            f.write(text)
    for name in POGEMA_MODULES:
        with open(os.path.join(pogema_checkout, 'pogema', name)) as src, \
                open(os.path.join(root, 'pogema', name), 'w') as dst:
            dst.write(src.read())


ap = argparse.ArgumentParser()
ap.add_argument('--pogema', required=True, help='checkout of Cognitive-AI-Systems/pogema (2.0)')
ap.add_argument('--srmt-env', help='the srmt_env program (cross-check mode)')
ap.add_argument('--seed', type=int, default=0)
ap.add_argument('--trials', type=int, default=300)
ap.add_argument('--unreachable', action='store_true',
                help='draw targets from any free cell, not only the start\'s component')
ap.add_argument('--record', metavar='SCENARIO',
                help="instead: print POGEMA's lines for this scenario (srmt_env replay's JSON), "
                     "with observations and a last {\"metrics\": ...} line, as the recorded "
                     "expectations in tests/assets/replay are made")
args = ap.parse_args()
if not args.record and not args.srmt_env:
    ap.error('--srmt-env is needed (or --record SCENARIO)')
workdir = tempfile.mkdtemp(prefix='pogema_xc_')
build_reference(args.pogema, os.path.join(workdir, 'ref'))
sys.path.insert(0, os.path.join(workdir, 'ref'))
import warnings  # noqa: E402
warnings.simplefilter('ignore')
import numpy as np  # noqa: E402
from pogema.grid_config import GridConfig  # noqa: E402
import pogema.envs as envs  # noqa: E402

_orig = envs.Pogema.move_agents


def _fixed(self, actions):
    # POGEMA PR #51: occupancy rebuilt from the active agents' final positions.
    _orig(self, actions)
    g = self.grid
    g.positions[:] = 0
    for i, (x, y) in enumerate(g.positions_xy):
        if g.is_active[i]:
            g.positions[x, y] = 1


envs.Pogema.move_agents = _fixed
BIN = args.srmt_env
rng = random.Random(args.seed)
N = args.trials


def components(grid):
    h, w = len(grid), len(grid[0]); lab = [[-1] * w for _ in range(h)]; comps = []
    for r in range(h):
        for c in range(w):
            if grid[r][c] or lab[r][c] >= 0: continue
            q = [(r, c)]; lab[r][c] = len(comps); cells = []
            while q:
                a, b = q.pop(); cells.append((a, b))
                for da, db in ((1,0),(-1,0),(0,1),(0,-1)):
                    x, y = a + da, b + db
                    if 0 <= x < h and 0 <= y < w and not grid[x][y] and lab[x][y] < 0:
                        lab[x][y] = len(comps); q.append((x, y))
            comps.append(cells)
    return lab, comps

def pogema_lines(scen):
    """POGEMA's replay of a scenario: one line per step (t = 0 after reset), then its metrics."""
    grid = [[1 if ch == '#' else 0 for ch in row] for row in scen['grid'].split('\n')]
    n = len(scen['agents_xy'])
    gc = GridConfig(map=grid, agents_xy=scen['agents_xy'], targets_xy=scen['targets_xy'],
                    collision_system=scen.get('collision_system', 'priority'),
                    on_target=scen.get('on_target', 'finish'), obs_radius=scen.get('obs_radius', 5),
                    max_episode_steps=scen.get('max_episode_steps', 64), seed=scen.get('seed', 0),
                    num_agents=n)
    env = envs._make_pogema(gc)
    obs, _ = env.reset()
    u = env.unwrapped

    def line(t, obs, rew, term, trunc):
        return {"t": t, "positions": [list(map(int, p)) for p in u.grid.get_agents_xy(ignore_borders=True)],
                "targets": [list(map(int, p)) for p in u.grid.get_targets_xy(ignore_borders=True)],
                "active": [bool(u.grid.is_active[i]) for i in range(n)],
                "rewards": [float(x) for x in rew], "terminated": [bool(x) for x in term],
                "truncated": [bool(x) for x in trunc],
                "obs": [np.asarray(o).astype(float).tolist() for o in obs]}
    want = [line(0, obs, [0.0] * n, [False] * n, [False] * n)]
    metrics = None
    for t, row in enumerate(scen['actions']):
        obs, rew, term, trunc, infos = env.step(list(row))
        want.append(line(t + 1, obs, rew, term, trunc))
        if all(term) or all(trunc):
            metrics = infos[0].get('metrics', {})
            break
    return want, metrics


if args.record:
    with open(args.record) as f:
        lines, metrics = pogema_lines(json.load(f))
    for ln in lines:
        print(json.dumps(ln, separators=(',', ':')))
    print(json.dumps({"metrics": {k: float(v) for k, v in (metrics or {}).items()}},
                     separators=(',', ':')))
    sys.exit(0)

fails = 0
for trial in range(N):
    h, w = rng.randint(2, 7), rng.randint(2, 7)
    grid = [[1 if rng.random() < 0.2 else 0 for _ in range(w)] for _ in range(h)]
    free = [(r, c) for r in range(h) for c in range(w) if not grid[r][c]]
    if len(free) < 2: continue
    lab, comps = components(grid)
    n = rng.randint(1, min(6, len(free)))
    starts = rng.sample(free, n)
    on_target = rng.choice(['finish', 'nothing', 'restart'])
    targets = []
    for s in starts:
        comp = free if args.unreachable else comps[lab[s[0]][s[1]]]
        if on_target == 'restart':
            if len(comp) < 2: break
            targets.append([list(rng.choice(comp)) for _ in range(rng.randint(2, 3))])
        else:
            targets.append(list(rng.choice(comp)))
    if len(targets) != n: continue
    coll = rng.choice(['priority', 'block_both', 'soft'])
    r = rng.randint(1, 3)
    steps = rng.randint(3, 14)
    actions = [[rng.randrange(5) for _ in range(n)] for _ in range(steps + 2)]
    scen = {"grid": "\n".join("".join('#' if v else '.' for v in row) for row in grid),
            "agents_xy": [list(s) for s in starts], "targets_xy": targets,
            "collision_system": coll, "on_target": on_target, "obs_radius": r,
            "max_episode_steps": steps, "seed": 0, "actions": actions}
    if on_target == 'restart' and any(len(t) == 1 for t in targets): continue
    want, metrics = pogema_lines(scen)
    path = os.path.join(workdir, f'scen_{trial}.json')
    json.dump(scen, open(path, 'w'))
    out = subprocess.run([BIN, 'replay', '--scenario', path, '--observations', '--metrics'],
                         capture_output=True, text=True)
    if out.returncode != 0:
        print('trial', trial, 'srmt_env failed:', out.stderr); fails += 1; continue
    got = [json.loads(l) for l in out.stdout.splitlines()]
    got_metrics = got[-1]['metrics']; got = got[:-1]
    bad = None
    if len(got) != len(want): bad = f'{len(got)} lines vs {len(want)}'
    else:
        for a, b in zip(got, want):
            for k in b:
                if k == 'rewards':
                    if any(abs(x - y) > 1e-6 for x, y in zip(a[k], b[k])): bad = (a['t'], k, a[k], b[k])
                elif a[k] != b[k]: bad = (a['t'], k, a[k], b[k])
                if bad: break
            if bad: break
    if not bad and metrics is not None:
        m = {'ISR': 'ISR', 'CSR': 'CSR', 'SoC': 'SoC', 'makespan': 'makespan', 'avg_throughput': 'avg_throughput'}
        for k, v in metrics.items():
            key = {'ep_length': 'ep_length'}.get(k, k)
            if key in got_metrics and abs(float(got_metrics[key]) - float(v)) > 1e-9:
                bad = ('metric', k, got_metrics[key], v)
    if bad:
        fails += 1
        print('trial', trial, coll, on_target, 'MISMATCH', bad, path)
print('checked', N, 'fails', fails)
sys.exit(1 if fails else 0)
