"""SRMT fleet from Python: POGEMA's environment API over the C++ environment, a vectorised
batch environment with numpy views of its buffers, the baselines and the trained SRMT as
policies, and the pogema-benchmark LMAPF suite.

    import srmt_fleet as sf
    env = sf.Env(sf.GridConfig(map_name="validation-random-seed-000", num_agents=16, seed=0,
                               on_target="restart", max_episode_steps=256))
    obs, infos = env.reset()
    policy = sf.BaselinePolicy("pibt")
    while True:
        obs, rewards, terminated, truncated, infos = env.step(policy.act(env))
        if all(terminated) or all(truncated):
            break
    print(infos[0]["metrics"])
"""
from ._core import baseline_names, benchmark_map, benchmark_map_names, data_dir  # noqa: F401
from .env import BatchEnv, Env, GridConfig, ParallelEnv, lmapf_instances  # noqa: F401
from .policies import BaselinePolicy, SrmtPolicy, run_episode, run_lmapf  # noqa: F401

__all__ = [
    "GridConfig", "Env", "ParallelEnv", "BatchEnv", "lmapf_instances",
    "BaselinePolicy", "SrmtPolicy", "run_episode", "run_lmapf",
    "benchmark_map", "benchmark_map_names", "baseline_names", "data_dir",
]
