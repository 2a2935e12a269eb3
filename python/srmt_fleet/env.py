"""The environment with POGEMA's API: GridConfig, Env (reset/step as pogema.pogema_v0 returns
them), a PettingZoo-style ParallelEnv, and BatchEnv, many environments stepped in C++ whose
observations, rewards and flags are numpy views of the pool's own buffers."""
import dataclasses
import os
from typing import List, Optional, Sequence, Union

import numpy as np

from . import _core

ACTIONS = 5  # 0 stay, 1 up, 2 down, 3 left, 4 right (POGEMA's order)


def _map_string(grid) -> str:
    """POGEMA's map forms: one string, a list of row strings, or rows of 0/1 (1 = obstacle)."""
    if isinstance(grid, str):
        return grid.strip("\n")
    rows = []
    for row in grid:
        if isinstance(row, str):
            rows.append(row)
        else:
            rows.append("".join("#" if int(v) else "." for v in row))
    return "\n".join(rows)


@dataclasses.dataclass
class GridConfig:
    """POGEMA's GridConfig keys (map or map_name, num_agents, seed, obs_radius, on_target,
    collision_system, observation_type, max_episode_steps, agents_xy, targets_xy), plus ours:
    reward_type, path_planner, pogema_version ("2.0" as POGEMA 2.x; "1.3" for the benchmark's
    published episodes) and episode_obs_radius. POGEMA's random map generation (size, density
    without a map) is not here: give a map or a pogema-benchmark map name."""
    map: Union[str, Sequence, None] = None
    map_name: Optional[str] = None
    num_agents: Optional[int] = None
    seed: Optional[int] = None
    obs_radius: int = 5
    on_target: str = "finish"
    collision_system: str = "priority"
    observation_type: str = "default"
    max_episode_steps: int = 64
    agents_xy: Optional[Sequence] = None
    targets_xy: Optional[Sequence] = None
    reward_type: str = "sparse"
    path_planner: str = "shortest"
    pogema_version: str = "2.0"
    episode_obs_radius: int = 0

    def map_string(self) -> str:
        if self.map is not None:
            return _map_string(self.map)
        if self.map_name is not None:
            return _core.benchmark_map(self.map_name)
        raise ValueError("GridConfig needs a map (a string or rows) or a map_name "
                         "(srmt_fleet.benchmark_map_names() lists them)")

    def options(self) -> dict:
        keys = ["obs_radius", "on_target", "collision_system", "observation_type",
                "max_episode_steps", "num_agents", "agents_xy", "targets_xy", "reward_type",
                "path_planner", "pogema_version", "episode_obs_radius"]
        d = {k: getattr(self, k) for k in keys}
        d["seed"] = self.seed if self.seed is not None else 0
        return d


def _random_seed() -> int:
    return int.from_bytes(os.urandom(4), "little") & 0x7FFFFFFF


class Env:
    """One environment, as pogema.pogema_v0(grid_config) behaves: reset() returns
    (observations, infos), step(actions) returns (observations, rewards, terminated,
    truncated, infos); observations are A arrays of shape (3, m, m) float32 (obstacles,
    agents, targets; m = 2 obs_radius + 1), rewards floats, the flags bools, infos one dict
    per agent with is_active, and infos[0]["metrics"] on the episode's last step."""

    def __init__(self, grid_config: Optional[GridConfig] = None, _instance=None, _overrides=None,
                 **kwargs):
        if _instance is not None:
            self.grid_config = None
            self._core = _core.Env(_instance, _overrides or {})
        else:
            if grid_config is None:
                grid_config = GridConfig(**kwargs)
            elif kwargs:
                grid_config = dataclasses.replace(grid_config, **kwargs)
            self.grid_config = grid_config
            self._core = _core.Env(grid_config.map_string(), grid_config.options())
        self.num_agents = self._core.num_agents

    @classmethod
    def from_instance(cls, instance, **overrides) -> "Env":
        """A benchmark instance (lmapf_instances()) as the suite runs it; overrides may set
        obs_radius, observation_type, path_planner and reward_type (a policy's view)."""
        return cls(_instance=instance, _overrides=overrides)

    def _observations(self) -> List[np.ndarray]:
        obs = np.array(self._core.observations, copy=True)
        return [obs[i] for i in range(self.num_agents)]

    def _infos(self) -> List[dict]:
        active = self._core.active
        infos = [{"is_active": bool(active[i])} for i in range(self.num_agents)]
        if self._core.done:
            infos[0]["metrics"] = self._core.metrics()
        return infos

    def reset(self, seed: Optional[int] = None, return_info: bool = True):
        if seed is None and self.grid_config is not None and self.grid_config.seed is None:
            seed = _random_seed()  # POGEMA: no seed, a new episode each reset
        self._core.reset(seed)
        obs = self._observations()
        return (obs, self._infos()) if return_info else obs

    def step(self, actions):
        self._core.step(np.asarray(actions, dtype=np.int32))
        return (self._observations(), [float(r) for r in self._core.rewards],
                [bool(t) for t in self._core.terminated], [bool(t) for t in self._core.truncated],
                self._infos())

    # POGEMA's accessors. ignore_borders=False gives POGEMA's padded coordinates (+obs_radius).
    def get_agents_xy(self, only_active: bool = False, ignore_borders: bool = False):
        return self._xy(self._core.positions(), only_active, ignore_borders)

    def get_targets_xy(self, only_active: bool = False, ignore_borders: bool = False):
        return self._xy(self._core.targets(), only_active, ignore_borders)

    def get_lifelong_targets_xy(self):
        """POGEMA 2.0's get_lifelong_targets_xy(ignore_borders=True) after reset."""
        return [[tuple(map(int, g)) for g in goals] for goals in self._core.lifelong_targets()]

    def _xy(self, xy, only_active, ignore_borders):
        shift = 0 if ignore_borders else self._core.obs_radius
        active = self._core.active
        return [(int(r) + shift, int(c) + shift) for i, (r, c) in enumerate(xy)
                if not only_active or active[i]]

    @property
    def elapsed_steps(self) -> int:
        return self._core.elapsed_steps

    @property
    def done(self) -> bool:
        return self._core.done

    def metrics(self) -> dict:
        return self._core.metrics()


class ParallelEnv:
    """PettingZoo's parallel API over Env: agents named "agent_<i>", dicts keyed by them; an
    agent that finished (on_target="finish") leaves `agents`. Spaces are described by
    observation_shape and ACTIONS (gymnasium is not a dependency)."""

    metadata = {"name": "srmt_fleet_pogema_v0"}

    def __init__(self, grid_config: Optional[GridConfig] = None, **kwargs):
        self.env = Env(grid_config, **kwargs)
        self.possible_agents = [f"agent_{i}" for i in range(self.env.num_agents)]
        self.agents = []
        m = 2 * self.env._core.obs_radius + 1
        self.observation_shape = (3, m, m)
        self.action_count = ACTIONS

    def reset(self, seed: Optional[int] = None, options=None):
        obs, infos = self.env.reset(seed=seed)
        self.agents = list(self.possible_agents)
        return ({a: obs[i] for i, a in enumerate(self.possible_agents)},
                {a: infos[i] for i, a in enumerate(self.possible_agents)})

    def step(self, actions: dict):
        index = {a: i for i, a in enumerate(self.possible_agents)}
        full = np.zeros(self.env.num_agents, dtype=np.int32)
        for a, act in actions.items():
            full[index[a]] = act
        obs, rewards, terminated, truncated, infos = self.env.step(full)
        live = self.agents
        out = ({a: obs[index[a]] for a in live}, {a: rewards[index[a]] for a in live},
               {a: terminated[index[a]] for a in live}, {a: truncated[index[a]] for a in live},
               {a: infos[index[a]] for a in live})
        self.agents = [a for a in live if not (terminated[index[a]] or truncated[index[a]])]
        return out


class BatchEnv:
    """num_envs environments on `maps` (one map for all, or one per env), stepped together in
    C++ by num_threads threads. observations (E, A, 3, m, m), rewards (E, A), terminated,
    truncated, active (E, A) and episode_done (E) are read-only numpy views of the pool's
    buffers, valid until the next step (no copy per step). With auto_reset an env that ends
    starts its next episode at once (Sample Factory's convention); last_metrics() has each
    env's last finished episode."""

    def __init__(self, maps, grid_config: GridConfig, num_envs: int, num_threads: int = 1,
                 seed: int = 0, auto_reset: bool = True):
        if isinstance(maps, (str,)):
            maps = [maps]
        maps = [_map_string(m) for m in maps]
        self._core = _core.BatchEnv(maps, grid_config.options(), num_envs, num_threads, seed,
                                    auto_reset)
        self.num_envs = self._core.num_envs
        self.num_agents = self._core.num_agents

    def reset(self):
        self._core.reset()
        return self._core.observations

    def step(self, actions):
        self._core.step(np.ascontiguousarray(actions, dtype=np.int32))
        c = self._core
        return c.observations, c.rewards, c.terminated, c.truncated, c.episode_done

    def __getattr__(self, name):
        if name in ("observations", "rewards", "terminated", "truncated", "active",
                    "episode_done", "last_metrics"):
            return getattr(self._core, name)
        raise AttributeError(name)


def lmapf_instances(set_name: str, limit: int = 0):
    """The instances of one pogema-benchmark LMAPF set ("random", "mazes", "warehouse",
    "movingai", "puzzles", "pathfinding") as the suite runs them: POGEMA 1.3's episodes of
    (map, num_agents, seed). limit > 0 keeps the first `limit` of each agent count."""
    return _core.lmapf_instances(set_name, limit)
