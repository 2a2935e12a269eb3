"""srmt_fleet.Env against POGEMA: the recorded POGEMA 2.0 and 1.3 episodes replayed through the
POGEMA-style API; the types reset and step return; refused input; ParallelEnv; BatchEnv's
numpy views."""
import json

import numpy as np
import pytest

import srmt_fleet as sf


def recorded(source_dir, version):
    path = source_dir / "tests" / "assets" / "pogema-episodes" / f"pogema-{version}.jsonl"
    with open(path) as f:
        return [json.loads(line) for line in f]


@pytest.mark.parametrize("version", ["2.0", "1.3"])
def test_recorded_pogema_episodes_replay_exactly(source_dir, version):
    episodes = recorded(source_dir, version)
    assert len(episodes) >= 20
    steps = 0
    for ep in episodes:
        sc = ep["scenario"]
        env = sf.Env(sf.GridConfig(map=sc["grid"], num_agents=sc["num_agents"], seed=sc["seed"],
                                   collision_system=sc["collision_system"],
                                   on_target=sc["on_target"], obs_radius=sc["obs_radius"],
                                   max_episode_steps=sc["max_episode_steps"],
                                   pogema_version=version))
        env.reset()
        want = ep["pogema"]
        where = f'{ep["set"]} {ep["map_name"]} agents {sc["num_agents"]} seed {sc["seed"]}'
        for t, state in enumerate(want):
            if t > 0:
                env.step(sc["actions"][t - 1])
                steps += 1
            got = env.get_agents_xy(ignore_borders=True)
            assert got == [tuple(p) for p in state["positions"]], f"{where} t={t}"
            assert env.get_targets_xy(ignore_borders=True) == [tuple(p) for p in state["targets"]], \
                f"{where} t={t}"
    assert steps > 2000


def test_reset_and_step_return_what_pogema_returns():
    cfg = sf.GridConfig(map="....\n.#..\n....\n..#.", num_agents=3, seed=4, obs_radius=2,
                        max_episode_steps=8, on_target="restart", collision_system="soft")
    env = sf.Env(cfg)
    obs, infos = env.reset()
    assert isinstance(obs, list) and len(obs) == 3
    assert obs[0].shape == (3, 5, 5) and obs[0].dtype == np.float32
    assert infos == [{"is_active": True}] * 3
    # Padded coordinates by default, as POGEMA's get_agents_xy().
    assert [(r - 2, c - 2) for r, c in env.get_agents_xy()] == env.get_agents_xy(ignore_borders=True)
    # The agent's own channel: itself at the window's centre.
    assert all(o[1, 2, 2] == 1.0 for o in obs)
    for step in range(8):
        obs, rewards, terminated, truncated, infos = env.step([1, 2, 3])
        assert all(isinstance(r, float) for r in rewards)
        assert all(isinstance(t, bool) for t in terminated + truncated)
        assert terminated == [False] * 3  # lifelong: never terminated
        assert truncated == [step == 7] * 3
    metrics = infos[0]["metrics"]
    for key in ("avg_throughput", "a_collisions", "o_collisions", "avg_agents_density", "SoC"):
        assert key in metrics
    with pytest.raises(Exception, match="ended|done|after"):
        env.step([0, 0, 0])
    # Observations are the caller's: a later step does not change them.
    obs2, _ = env.reset(seed=4)
    kept = obs2[0].copy()
    env.step([4, 4, 4])
    assert np.array_equal(obs2[0], kept)


def test_a_pogema_map_list_and_a_benchmark_map_name_are_accepted():
    rows = [[0, 0, 0], [0, 1, 0], [0, 0, 0]]
    a = sf.Env(map=rows, num_agents=2, seed=1)
    b = sf.Env(map=["...", ".#.", "..."], num_agents=2, seed=1)
    a.reset()
    b.reset()
    assert a.get_agents_xy() == b.get_agents_xy()
    name = "validation-random-seed-000"
    assert name in sf.benchmark_map_names()
    env = sf.Env(map_name=name, num_agents=4, seed=0)
    env.reset()
    assert len(env.get_agents_xy()) == 4


def test_bad_input_is_refused_by_name():
    with pytest.raises(ValueError, match="map"):
        sf.Env(sf.GridConfig(num_agents=2))
    with pytest.raises(ValueError, match="collision_system"):
        sf.Env(map="...", num_agents=1, collision_system="bounce")
    with pytest.raises(ValueError, match="obs_radius"):
        sf.Env(map="...", num_agents=1, obs_radius=0)
    with pytest.raises(ValueError, match="unknown map"):
        sf.Env(map_name="no-such-map", num_agents=1)
    env = sf.Env(map="....", num_agents=2, seed=0)
    env.reset()
    with pytest.raises(ValueError, match="expected 2 actions"):
        env.step([0])
    with pytest.raises(ValueError, match="action"):
        env.step([0, 9])


def test_parallel_env_drops_finished_agents():
    env = sf.ParallelEnv(map=".....", agents_xy=[(0, 0), (0, 4)], targets_xy=[(0, 1), (0, 3)],
                         on_target="finish", max_episode_steps=10)
    obs, infos = env.reset(seed=0)
    assert env.agents == ["agent_0", "agent_1"] and obs["agent_0"].shape == env.observation_shape
    obs, rewards, term, trunc, infos = env.step({"agent_0": 4, "agent_1": 0})
    assert term["agent_0"] and rewards["agent_0"] == 1.0 and not term["agent_1"]
    assert env.agents == ["agent_1"]
    obs, rewards, term, trunc, infos = env.step({"agent_1": 3})
    assert term == {"agent_1": True} and env.agents == []


def test_batch_env_hands_out_views_of_its_own_buffers():
    cfg = sf.GridConfig(num_agents=8, on_target="restart", max_episode_steps=16)
    env = sf.BatchEnv(sf.benchmark_map("validation-mazes-seed-000"), cfg, num_envs=4,
                      num_threads=2, seed=7)
    obs = env.reset()
    assert obs.shape == (4, 8, 3, 11, 11) and obs.dtype == np.float32
    assert not obs.flags.writeable and not obs.flags.owndata
    rng = np.random.default_rng(0)
    before = obs.copy()
    for step in range(16):
        obs2, rewards, terminated, truncated, done = env.step(rng.integers(0, 5, size=(4, 8)))
        assert np.shares_memory(obs, obs2), "a step must not copy the observations"
    assert not np.array_equal(before, obs)
    assert done.all() and len(env.last_metrics()) == 4
    assert all(m["steps"] == 16 for m in env.last_metrics())
    with pytest.raises(ValueError, match="expected 32 actions"):
        env.step(np.zeros(31, dtype=np.int32))
