"""Policies for srmt_fleet.Env, or for another POGEMA-style loop: the baselines (pibt,
follower-planner, shortest-path, random) and a trained SRMT checkpoint; the LMAPF suite."""
from typing import Optional

import numpy as np

from . import _core
from .env import Env


class BaselinePolicy:
    """One of srmt_fleet.baseline_names(). act(env) on our Env; act_on_state(map, positions,
    targets, ...) on any episode's state (unpadded (row, col), as POGEMA's
    get_agents_xy(ignore_borders=True)), e.g. a pogema environment's; act_pogema(env) reads a
    pogema environment directly."""

    def __init__(self, name: str, seed: int = 0):
        self.name = name
        self._core = _core.Baseline(name, seed)

    def reset(self, seed: int = 0):
        self._core.reset(seed)

    def act(self, env: Env) -> np.ndarray:
        return self._core.act(env._core)

    def act_on_state(self, map, positions, targets, active=None, collision_system="soft",
                     obs_radius=5) -> np.ndarray:
        from .env import _map_string
        return self._core.act_on_state(_map_string(map), positions, targets, active,
                                       collision_system, obs_radius)

    def act_pogema(self, pogema_env) -> np.ndarray:
        """A pogema.pogema_v0 environment's current state (its grid, agents and targets)."""
        cfg = pogema_env.grid_config
        obstacles = pogema_env.grid.get_obstacles(ignore_borders=True)
        return self.act_on_state(obstacles.tolist(), pogema_env.get_agents_xy(ignore_borders=True),
                                 pogema_env.get_targets_xy(ignore_borders=True),
                                 list(pogema_env.grid.is_active.values()), cfg.collision_system,
                                 cfg.obs_radius)


class SrmtPolicy:
    """A trained SRMT checkpoint (safetensors from srmt_train / srmt_learner). Its memory,
    history and shared memory are carried between the steps of an episode; begin_episode
    starts them again. The environment must have env_options() (the model's obs_radius, the
    SRMT observation and the path planner it was trained with): Env(config, **policy.env_options())
    or Env.from_instance(instance, **policy.env_options()). Actions are sampled from
    softmax(logits / temperature) with a stream seeded from (seed, the episode's seed), as
    srmt_eval samples them, or argmax with greedy=True."""

    def __init__(self, checkpoint: str, greedy: bool = False, seed: int = 0,
                 temperature: float = 1.0, path_planner: str = "shortest"):
        self._core = _core.Srmt(str(checkpoint), greedy, seed, temperature, path_planner)

    def env_options(self) -> dict:
        return self._core.env_options()

    def begin_episode(self, env: Env, seed: Optional[int] = None):
        self._core.begin_episode(env._core, seed)

    def act(self, env: Env) -> np.ndarray:
        return self._core.act(env._core)


def run_episode(env: Env, policy, seed: Optional[int] = None, record_actions: bool = False):
    """Resets `env` (with `seed`, else its configured seed), runs `policy` to the end and
    returns the episode's metrics (and the actions taken, (steps, A), when asked)."""
    env._core.reset(seed)
    if isinstance(policy, SrmtPolicy):
        policy.begin_episode(env)
    elif isinstance(policy, BaselinePolicy):
        policy.reset(env._core.episode_seed)
    actions = []
    while not env.done:
        a = policy.act(env)
        if record_actions:
            actions.append(np.array(a, copy=True))
        env._core.step(a)
    metrics = env.metrics()
    return (metrics, np.array(actions, dtype=np.int32)) if record_actions else metrics


def run_lmapf(set_name: str, out: str, baseline: str = "", checkpoint: str = "",
              path_planner: str = "shortest", temperature: float = 1.0, greedy: bool = False,
              seed: int = 0, limit: int = 0, threads: int = 2, method: str = "") -> dict:
    """One pogema-benchmark LMAPF set with a baseline or a checkpoint, as
    `srmt_eval --suite lmapf --sets <set>` runs it: <out>/<set id>/<method>.json in the
    published layout, the tables and six metrics against the published methods. Returns the
    printed log and the results folder."""
    if bool(baseline) == bool(checkpoint):
        raise ValueError("give one of baseline or checkpoint")
    return _core.run_lmapf(set_name, str(out), baseline, str(checkpoint), path_planner,
                           temperature, greedy, seed, limit, threads, method)
