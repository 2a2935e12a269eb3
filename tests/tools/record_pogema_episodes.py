#!/usr/bin/env python3
"""Records POGEMA episodes on the POGEMA benchmark's maps, as fixtures for our environment.

A developer tool, not run by CI (POGEMA is not a Debian package). Each output line is one
benchmark instance (map string + num_agents + seed, with the experiment's collision_system,
on_target and max_episode_steps) and what POGEMA made of it: agent placement at t=0 and the
positions and (lifelong) targets after every step. No positions are given to POGEMA, so the
fixture checks that we *generate* the same episodes (starts, first targets, every new goal).

The env is built as pogema-toolbox's MultiMapWrapper builds it: a GridConfig from the map
STRING (so POGEMA's own GridConfig.str_map_to_list turns `@ $ !` into possible_agents_xy /
possible_targets_xy), deep-copied, seed set, one env.reset(seed=seed). POGEMA is imported at run
time from a checkout outside this repository (--pogema, the directory that holds `pogema/`), with

  * a stand-in `gymnasium` module: POGEMA only subclasses Env/Wrapper and builds spaces;
  * POGEMA's `pogema/__init__.py` not executed: the package is registered with its real
    directory as __path__ and `pogema.GridConfig` set, which is all the env modules import from
    it (the real __init__ pulls in A*, PettingZoo/SampleFactory integrations, SVG animation);
  * POGEMA PR #51's occupancy fix patched onto envs.Pogema.move_agents (as in
    tests/env/pogema_crosscheck.py; our environment implements the fixed behaviour).

The env class is the one `_make_pogema` picks for on_target (PogemaLifeLong, PogemaCoopFinish,
Pogema); its wrappers (time limit, metrics, animation) do not change the state, and the time
limit is applied here: at most max_episode_steps steps are recorded.

Actions: per agent, one greedy shortest-path step toward its current target (BFS on the map,
ignoring other agents; POGEMA's action order 0 stay, 1 up, 2 down, 3 left, 4 right), replaced
with probability 0.2 by a random action (seeded random.Random per instance), so lifelong goals
are reached and redrawn many times. The actions passed to env.step are recorded (POGEMA's soft
collision system rewrites its actions list in place, so it gets a copy).

    # POGEMA 2.0 (needs pydantic 2, numpy, PyYAML); POGEMA 1.3 the same with pydantic 1
    tests/tools/record_pogema_episodes.py --pogema /tmp/pogema-2.0 --version-label 2.0 \\
        --out tests/assets/pogema-episodes/pogema-2.0.jsonl \\
        --instance 03-warehouse:wfi_warehouse:192:72 --instance 03-warehouse:wfi_warehouse:128:8
    # compare the benchmark yaml's precomputed scenarios with what POGEMA generates:
    tests/tools/record_pogema_episodes.py --pogema /tmp/pogema-2.0 --check-scenarios
    # where two recordings first differ:
    tests/tools/record_pogema_episodes.py --diff A.jsonl B.jsonl

See tests/assets/pogema-episodes/README.md for the exact commands that made the fixtures.
"""
import argparse
import copy
import importlib
import json
import os
import random
import sys
import time
import types
import warnings
from collections import deque

REPO = os.path.abspath(os.path.join(os.path.dirname(__file__), '..', '..'))

# Benchmark sets: (set name, experiment yaml). The maps are in <set>-maps.yaml.
SETS = [
    ('01-random', '01-random-lmapf.yaml'),
    ('02-mazes', '02-mazes-lmapf.yaml'),
    ('03-warehouse', '03-warehouse-lmapf.yaml'),
    ('04-movingai', '04-movingai-lmapf.yaml'),
    ('05-puzzles', '05-puzzles-lmapf.yaml'),
    ('06-pathfinding', '06-pathfinding-mapf.yaml'),
]
OBS_RADIUS = 5          # POGEMA's default; the benchmark yamls do not set it
RANDOM_ACTION_P = 0.2   # probability that an agent's greedy action is replaced by a random one
# POGEMA's MOVES, in action order: 0 stay, 1 up, 2 down, 3 left, 4 right.
MOVES = [(0, 0), (-1, 0), (1, 0), (0, -1), (0, 1)]


# --------------------------------------------------------------------------------------------
# Loading POGEMA from a checkout
# --------------------------------------------------------------------------------------------

def install_gymnasium_stub():
    """Just what POGEMA's env, grid and wrapper modules touch of gymnasium (nothing semantic)."""
    gym = types.ModuleType('gymnasium')

    class Env:
        @property
        def unwrapped(self):
            return self

    class Wrapper:
        def __init__(self, env):
            self.env = env

        @property
        def unwrapped(self):
            return self.env.unwrapped

    class TimeLimit(Wrapper):  # POGEMA 1.3's MultiTimeLimit subclasses it (never built here)
        def __init__(self, env, max_episode_steps=None):
            super().__init__(env)
            self._max_episode_steps = max_episode_steps
            self._elapsed_steps = None

    class Box:
        def __init__(self, low=None, high=None, shape=None, dtype=None):
            self.shape = shape

    class Discrete:
        def __init__(self, n):
            self.n = n

    class Dict(dict):
        def __init__(self, **kw):
            super().__init__(**kw)

    class ResetNeeded(Exception):
        pass

    spaces = types.ModuleType('gymnasium.spaces')
    spaces.Box, spaces.Discrete, spaces.Dict = Box, Discrete, Dict
    error = types.ModuleType('gymnasium.error')
    error.ResetNeeded = ResetNeeded
    wrappers = types.ModuleType('gymnasium.wrappers')
    wrappers.TimeLimit = TimeLimit
    gym.Env, gym.Wrapper, gym.spaces, gym.error, gym.wrappers = Env, Wrapper, spaces, error, wrappers
    sys.modules.update({'gymnasium': gym, 'gymnasium.spaces': spaces,
                        'gymnasium.error': error, 'gymnasium.wrappers': wrappers})


def load_pogema(checkout):
    """Imports POGEMA's real grid_config, grid, generator and envs modules from `checkout`."""
    pkg_dir = os.path.join(os.path.abspath(checkout), 'pogema')
    if not os.path.isfile(os.path.join(pkg_dir, 'envs.py')):
        sys.exit(f'{checkout}: no pogema/envs.py (pass the directory that holds pogema/)')
    install_gymnasium_stub()
    pkg = types.ModuleType('pogema')
    pkg.__path__ = [pkg_dir]
    pkg.__file__ = os.path.join(pkg_dir, '__init__.py')
    sys.modules['pogema'] = pkg
    grid_config = importlib.import_module('pogema.grid_config')
    pkg.GridConfig = grid_config.GridConfig  # generator.py does `from pogema import GridConfig`
    envs = importlib.import_module('pogema.envs')
    generator = importlib.import_module('pogema.generator')

    original_move_agents = envs.Pogema.move_agents

    def move_agents_pr51(self, actions):
        # POGEMA PR #51: the occupancy map is rebuilt from the active agents' final positions
        # (the unpatched soft collision system loses agents from it in follow chains).
        original_move_agents(self, actions)
        g = self.grid
        g.positions[:] = 0
        for i, (x, y) in enumerate(g.positions_xy):
            if g.is_active[i]:
                g.positions[x, y] = 1

    envs.Pogema.move_agents = move_agents_pr51
    return types.SimpleNamespace(GridConfig=grid_config.GridConfig, envs=envs,
                                 generator=generator, dir=pkg_dir)


def make_env(pg, map_str, env_cfg, num_agents, seed):
    """The env pogema-toolbox's MultiMapWrapper evaluates: fresh GridConfig, one reset."""
    cfg = pg.GridConfig(map=map_str, num_agents=num_agents, seed=seed,
                        collision_system=env_cfg['collision_system'],
                        on_target=env_cfg['on_target'],
                        max_episode_steps=env_cfg['max_episode_steps'],
                        observation_type=env_cfg.get('observation_type', 'default'),
                        obs_radius=OBS_RADIUS)
    cfg = copy.deepcopy(cfg)
    cfg.seed = seed
    env_class = {'restart': pg.envs.PogemaLifeLong, 'nothing': pg.envs.PogemaCoopFinish,
                 'finish': pg.envs.Pogema}[cfg.on_target]
    env = env_class(grid_config=cfg)
    env.reset(seed=seed)
    return env


def xy_list(points):
    return [[int(x), int(y)] for x, y in points]


# --------------------------------------------------------------------------------------------
# Benchmark data
# --------------------------------------------------------------------------------------------

def yaml_load(path, drop_scenarios=False):
    import yaml
    with open(path) as f:
        text = f.read()
    if drop_scenarios:
        # The experiment yamls are dumped with sorted top-level keys; `scenarios:` (megabytes of
        # precomputed goals) is not needed to build environments.
        cut = text.find('\nscenarios:')
        if cut >= 0:
            text = text[:cut + 1]
    return yaml.load(text, Loader=getattr(yaml, 'CSafeLoader', yaml.SafeLoader))


def grid_search(value):
    return list(value['grid_search']) if isinstance(value, dict) else [value]


def load_set(bench_dir, set_name, experiment, with_scenarios=False):
    exp = yaml_load(os.path.join(bench_dir, experiment), drop_scenarios=not with_scenarios)
    maps = yaml_load(os.path.join(bench_dir, f'{set_name}-maps.yaml'))
    return exp['environment'], maps, exp.get('scenarios', {})


def pick_instances(env_cfg, k, rng):
    """k (map, num_agents, seed) from the set's grid search: the largest and smallest agent
    counts twice each first, then the others; the first seed of the grid first."""
    names = grid_search(env_cfg['map_name'])
    rng.shuffle(names)
    counts = sorted(set(grid_search(env_cfg['num_agents'])))
    rest = counts[1:-1]
    rng.shuffle(rest)
    counts_order = ([counts[-1], counts[0]] * 2 + rest) if len(counts) > 1 else counts
    seeds = grid_search(env_cfg['seed'])
    seeds_order = seeds[:1] + rng.sample(seeds[1:], len(seeds) - 1)
    return [(names[i % len(names)], counts_order[i % len(counts_order)],
             seeds_order[i % len(seeds_order)]) for i in range(k)]


# --------------------------------------------------------------------------------------------
# The acting policy
# --------------------------------------------------------------------------------------------

class GreedyPolicy:
    """One shortest-path step toward the agent's target, ignoring other agents."""

    def __init__(self, obstacles):
        self.h, self.w = len(obstacles), len(obstacles[0])
        self.free = [[not obstacles[r][c] for c in range(self.w)] for r in range(self.h)]
        self.cache = {}  # target -> BFS distances from it (flat list, -1 unreachable)

    def distances(self, target):
        d = self.cache.get(target)
        if d is None:
            h, w, free = self.h, self.w, self.free
            d = [-1] * (h * w)
            tr, tc = target
            d[tr * w + tc] = 0
            q = deque([(tr, tc)])
            while q:
                r, c = q.popleft()
                nd = d[r * w + c] + 1
                for dr, dc in MOVES[1:]:
                    nr, nc = r + dr, c + dc
                    if 0 <= nr < h and 0 <= nc < w and free[nr][nc] and d[nr * w + nc] < 0:
                        d[nr * w + nc] = nd
                        q.append((nr, nc))
            self.cache[target] = d
        return d

    def action(self, pos, target):
        d = self.distances(tuple(target))
        here = d[pos[0] * self.w + pos[1]]
        if here <= 0:  # on the target, or it is unreachable
            return 0
        for a in range(1, 5):
            r, c = pos[0] + MOVES[a][0], pos[1] + MOVES[a][1]
            if 0 <= r < self.h and 0 <= c < self.w and d[r * self.w + c] == here - 1:
                return a
        return 0


# --------------------------------------------------------------------------------------------
# Recording
# --------------------------------------------------------------------------------------------

def record_instance(pg, set_name, map_name, map_str, env_cfg, n, seed, steps, base_seed, label):
    env = make_env(pg, map_str, env_cfg, n, seed)
    grid = env.grid
    policy = GreedyPolicy(grid.get_obstacles(ignore_borders=True).astype(int).tolist())
    rng = random.Random(f'{base_seed}/{set_name}/{map_name}/{n}/{seed}')

    def line(t):
        return {'t': t, 'positions': xy_list(grid.get_agents_xy(ignore_borders=True)),
                'targets': xy_list(grid.get_targets_xy(ignore_borders=True))}

    lines = [line(0)]
    goals = [[tuple(t)] for t in lines[0]['targets']]  # every goal each agent was given
    precomputed = None
    if env_cfg['on_target'] == 'restart' and hasattr(env, 'get_lifelong_targets_xy'):
        precomputed = env.get_lifelong_targets_xy(ignore_borders=True)  # POGEMA 2.0 only
    actions = []
    for t in range(min(steps, env_cfg['max_episode_steps'])):
        prev = lines[-1]
        row = []
        for i in range(n):
            a = policy.action(prev['positions'][i], prev['targets'][i])
            if rng.random() < RANDOM_ACTION_P:
                a = rng.randrange(5)
            row.append(a)
        actions.append(row)
        _, _, terminated, _, _ = env.step(list(row))
        cur = line(t + 1)
        lines.append(cur)
        for i in range(n):
            if cur['positions'][i] == prev['targets'][i] and env_cfg['on_target'] == 'restart':
                goals[i].append(tuple(cur['targets'][i]))  # reached: a new goal was drawn
        if all(terminated):
            break
    record = {'set': set_name, 'map_name': map_name, 'pogema_version': label,
              'scenario': {'grid': map_str, 'num_agents': n, 'seed': seed,
                           'collision_system': env_cfg['collision_system'],
                           'on_target': env_cfg['on_target'], 'obs_radius': OBS_RADIUS,
                           'max_episode_steps': env_cfg['max_episode_steps'],
                           'actions': actions},
              'pogema': lines}
    return record, goals, precomputed


def is_prefix(short, long):
    return len(short) <= len(long) and all(tuple(a) == tuple(b) for a, b in zip(short, long))


def cmd_record(pg, args):
    out = open(args.out, 'w') if args.out != '-' else sys.stdout
    total_lines = total_goals = 0
    for set_name, experiment in SETS:
        if args.sets and set_name not in args.sets:
            continue
        env_cfg, maps, scenarios = load_set(args.benchmark, set_name, experiment,
                                            with_scenarios=args.compare_yaml)
        # The yaml has one scenario per (map, seed), for the largest agent count; the
        # benchmark's evaluator runs smaller counts on its first num_agents agents.
        by_key = {(s['map_name'], s['seed']): s for s in scenarios.values()}
        instances = pick_instances(env_cfg, args.instances_per_set,
                                   random.Random(f'{args.seed}/{set_name}'))
        for extra in args.instance or []:
            extra_set, map_name, n, seed = extra.split(':')
            if extra_set == set_name:
                instances.append((map_name, int(n), int(seed)))
        for map_name, n, seed in instances:
            t0 = time.time()
            steps = args.steps if n < 192 else args.steps_large
            rec, goals, pre = record_instance(pg, set_name, map_name, maps[map_name], env_cfg,
                                              n, seed, steps, args.seed, args.version_label)
            out.write(json.dumps(rec, separators=(',', ':')) + '\n')
            out.flush()
            redraws = sum(len(g) - 1 for g in goals)
            total_lines += 1
            total_goals += redraws
            note = ''
            if pre is not None:
                bad = sum(not is_prefix(g, p) for g, p in zip(goals, pre))
                note += f' live-goals-prefix-of-get_lifelong_targets_xy: {n - bad}/{n}'
            s = by_key.get((map_name, seed))
            if s is not None and len(s['agents_xy']) >= n:
                starts = rec['pogema'][0]['positions'] == s['agents_xy'][:n]
                note += f' yaml scenario[:{n}]: starts {"==" if starts else "!="}, '
                if env_cfg['on_target'] == 'restart':
                    bad = sum(not is_prefix(g, y) for g, y in zip(goals, s['targets_xy']))
                    note += f'live goals prefix of yaml {n - bad}/{n}'
                else:
                    same = rec['pogema'][0]['targets'] == s['targets_xy'][:n]
                    note += f'targets {"==" if same else "!="}'
            print(f'{set_name} {map_name} n={n} seed={seed}: {len(rec["pogema"]) - 1} steps, '
                  f'{redraws} goals redrawn{note} ({time.time() - t0:.1f}s)', file=sys.stderr)
    if out is not sys.stdout:
        out.close()
    print(f'{total_lines} instances, {total_goals} lifelong goals redrawn', file=sys.stderr)


# --------------------------------------------------------------------------------------------
# --check-scenarios: the benchmark yaml's precomputed scenarios vs POGEMA
# --------------------------------------------------------------------------------------------

class CountingRng:
    """Wraps a numpy Generator and counts its choice() calls (delegates everything)."""

    def __init__(self, rng):
        self.rng, self.calls = rng, 0

    def choice(self, *a, **kw):
        self.calls += 1
        return self.rng.choice(*a, **kw)


def cmd_check(pg, args):
    stats = {'possible_calls': 0, 'rejections': 0, 'same_cell': 0}
    original = pg.envs.generate_from_possible_targets

    def counted(rnd_generator, possible_positions, position):
        # POGEMA compares the unpadded candidate with the padded `position`, so it rejects the
        # cell `position` names as an unpadded one and accepts the agent's own cell.
        proxy = CountingRng(rnd_generator)
        new = original(proxy, possible_positions, position)
        stats['possible_calls'] += 1
        stats['rejections'] += proxy.calls - 1
        r = OBS_RADIUS
        stats['same_cell'] += (int(new[0]) + r, int(new[1]) + r) == tuple(map(int, position))
        return new

    pg.envs.generate_from_possible_targets = counted
    has_sequences = hasattr(pg.envs.PogemaLifeLong, 'get_lifelong_targets_xy')
    for set_name, experiment in SETS:
        if args.sets and set_name not in args.sets:
            continue
        t0 = time.time()
        env_cfg, maps, scenarios = load_set(args.benchmark, set_name, experiment, True)
        n_scen = starts_ok = first_ok = seq_ok = agents = agent_seq_ok = agent_prefix = 0
        dup_yaml = 0
        first_bad = []
        for sname, s in sorted(scenarios.items()):
            n = len(s['agents_xy'])
            env = make_env(pg, maps[s['map_name']], env_cfg, n, s['seed'])
            starts = xy_list(env.grid.get_agents_xy(ignore_borders=True))
            firsts = xy_list(env.grid.get_targets_xy(ignore_borders=True))
            n_scen += 1
            starts_ok += starts == s['agents_xy']
            if env_cfg['on_target'] != 'restart':  # one target per agent (06-pathfinding)
                first_ok += firsts == s['targets_xy']
                if (starts, firsts) != (s['agents_xy'], s['targets_xy']) and len(first_bad) < 3:
                    first_bad.append((sname, s['map_name'], s['seed'], starts, firsts))
                continue
            first_ok += firsts == [seq[0] for seq in s['targets_xy']]
            dup_yaml += sum(a == b for seq in s['targets_xy'] for a, b in zip(seq, seq[1:]))
            if has_sequences:
                seqs = [xy_list(q) for q in env.get_lifelong_targets_xy(ignore_borders=True)]
                seq_ok += seqs == s['targets_xy']
                agents += n
                agent_seq_ok += sum(a == b for a, b in zip(seqs, s['targets_xy']))
                agent_prefix += sum(is_prefix(b, a) or is_prefix(a, b)
                                    for a, b in zip(seqs, s['targets_xy']))
                if seqs != s['targets_xy'] and len(first_bad) < 3:
                    i = next(i for i in range(n) if seqs[i] != s['targets_xy'][i])
                    first_bad.append((sname, s['map_name'], s['seed'], i,
                                      s['targets_xy'][i][:6], seqs[i][:6]))
            elif starts != s['agents_xy'] and len(first_bad) < 3:
                first_bad.append((sname, s['map_name'], s['seed'], starts[:4], s['agents_xy'][:4]))
        msg = (f'{set_name}: {n_scen} scenarios; starts equal {starts_ok}/{n_scen}; '
               f'first targets equal {first_ok}/{n_scen}')
        if has_sequences and env_cfg['on_target'] == 'restart':
            msg += (f'; get_lifelong_targets_xy == yaml targets_xy: {seq_ok}/{n_scen} scenarios,'
                    f' {agent_seq_ok}/{agents} agents ({agent_prefix} agents one a prefix of the'
                    f' other)')
        msg += f'; consecutive equal goals in yaml: {dup_yaml} ({time.time() - t0:.0f}s)'
        print(msg)
        for bad in first_bad:
            print('   first differences:', bad)
    print(f'generate_from_possible_targets: {stats["possible_calls"]} draws, '
          f'{stats["rejections"]} candidates rejected for equalling the padded position, '
          f'{stats["same_cell"]} new goals equal to the agent\'s own cell')
    pg.envs.generate_from_possible_targets = original


# --------------------------------------------------------------------------------------------
# --diff: where two recordings (e.g. POGEMA 1.3 and 2.0) first differ
# --------------------------------------------------------------------------------------------

def cmd_diff(path_a, path_b):
    with open(path_a) as fa, open(path_b) as fb:
        recs_a = [json.loads(x) for x in fa]
        recs_b = [json.loads(x) for x in fb]
    same = 0
    for a, b in zip(recs_a, recs_b):
        sa, sb = a['scenario'], b['scenario']
        key = f"{a['set']} {a['map_name']} n={sa['num_agents']} seed={sa['seed']}"
        if (sa, a['pogema']) == (sb, b['pogema']):
            same += 1
            continue
        if {k: v for k, v in sa.items() if k != 'actions'} != \
                {k: v for k, v in sb.items() if k != 'actions'}:
            print(f'{key}: different instances')
            continue
        lines_a, lines_b = a['pogema'], b['pogema']
        differ = [t for t, (x, y) in enumerate(zip(lines_a, lines_b)) if x != y]
        if not differ:
            print(f'{key}: {len(lines_a)} vs {len(lines_b)} lines')
            continue
        t = differ[0]
        x, y = lines_a[t], lines_b[t]
        field = 'positions' if x['positions'] != y['positions'] else 'targets'
        i = next(i for i in range(len(x[field])) if x[field][i] != y[field][i])
        actions = next((k for k, (p, q) in enumerate(zip(sa['actions'], sb['actions'])) if p != q),
                       None)
        print(f'{key}: first differs at t={t}, agent {i} {field}: {x[field][i]} vs {y[field][i]} '
              f'(agent at {x["positions"][i]} vs {y["positions"][i]}; target before '
              f'{lines_a[t - 1]["targets"][i] if t else None}); {len(differ)} of '
              f'{len(lines_a)} lines differ; actions first differ at step '
              f'{actions if actions is not None else "never"}')
    print(f'identical: {same} of {len(recs_a)} instances')


def main():
    ap = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    ap.add_argument('--pogema',
                    help='a POGEMA checkout (the directory that holds pogema/envs.py)')
    ap.add_argument('--version-label', default='2.0', help='pogema_version written on each line')
    ap.add_argument('--out', default='-', help='output JSON Lines file (- for stdout)')
    ap.add_argument('--steps', type=int, default=96, help='steps per instance (at most)')
    ap.add_argument('--steps-large', type=int, default=None,
                    help='steps for instances of 192 agents or more (default: --steps)')
    ap.add_argument('--instances-per-set', type=int, default=8,
                    help='instances picked from each set\'s grid search')
    ap.add_argument('--seed', type=int, default=0,
                    help='seeds the choice of instances and the random actions')
    ap.add_argument('--benchmark', default=os.path.join(REPO, 'data', 'pogema-benchmark'),
                    help='directory of the benchmark yamls')
    ap.add_argument('--instance', action='append', metavar='SET:MAP:N:SEED',
                    help='also record this instance, after the set\'s picked ones (repeatable)')
    ap.add_argument('--sets', nargs='*', help='only these sets (e.g. 03-warehouse)')
    ap.add_argument('--compare-yaml', action='store_true',
                    help='also compare the recorded starts and goals with the first num_agents '
                         'agents of the yaml scenario of the same (map, seed) (slow to load)')
    ap.add_argument('--diff', nargs=2, metavar=('A', 'B'),
                    help='instead: report where two recordings first differ (no POGEMA needed)')
    ap.add_argument('--check-scenarios', action='store_true',
                    help='instead of recording: compare every scenario in the benchmark yamls '
                         '(starts, targets and, with POGEMA 2.0, the lifelong goal sequences from '
                         'get_lifelong_targets_xy) with what POGEMA generates, and report')
    args = ap.parse_args()
    if args.diff:
        cmd_diff(*args.diff)
        return
    if args.steps_large is None:
        args.steps_large = args.steps
    if not args.pogema:
        ap.error('--pogema is required')
    warnings.simplefilter('ignore')  # POGEMA warns about components; not about what we record
    pg = load_pogema(args.pogema)
    import numpy as np
    import pydantic
    print(f'POGEMA from {pg.dir}; numpy {np.__version__}, pydantic {pydantic.VERSION}, '
          f'Python {sys.version.split()[0]}', file=sys.stderr)
    if args.check_scenarios:
        cmd_check(pg, args)
    else:
        cmd_record(pg, args)


if __name__ == '__main__':
    main()
