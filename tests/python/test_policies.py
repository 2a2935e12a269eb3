"""srmt_fleet's policies: a trained SRMT run from Python takes the actions srmt_eval takes
(every per-instance metric of the suite's results equal, collisions and density included);
a baseline acts the same on the environment and on a POGEMA-style state; the LMAPF runner
writes the published layout; the packaged PyTorch module loads a shipped checkpoint."""
import json
import os
import subprocess

import numpy as np
import pytest

import srmt_fleet as sf

BC = "data/weights/srmt-lmapf-lite-bc/weights.safetensors"


def test_srmt_from_python_acts_as_srmt_eval(source_dir, build_dir, tmp_path):
    checkpoint = source_dir / BC
    out = tmp_path / "eval"
    subprocess.run([str(build_dir / "actor" / "eval" / "srmt_eval"), "--checkpoint", str(checkpoint),
                    "--suite", "lmapf", "--sets", "mazes", "--limit", "1", "--threads", "2",
                    "--name", "SRMT-BC", "--out", str(out)], check=True, capture_output=True)
    with open(out / "02-mazes" / "SRMT-BC.json") as f:
        theirs = {(r["env_grid_search"]["map_name"], r["env_grid_search"]["num_agents"]): r["metrics"]
                  for r in json.load(f)}
    policy = sf.SrmtPolicy(checkpoint)
    instances = sf.lmapf_instances("mazes", limit=1)
    assert len(instances) == len(theirs) >= 4
    for inst in instances:
        env = sf.Env.from_instance(inst, **policy.env_options())
        ours, actions = sf.run_episode(env, policy, record_actions=True)
        want = theirs[(inst.map_name, inst.num_agents)]
        where = f"{inst.map_name} agents {inst.num_agents}"
        assert actions.shape == (inst.max_episode_steps, inst.num_agents)
        assert ours["avg_throughput"] == want["avg_throughput"], where
        assert ours["a_collisions"] == want["a_collisions"], where
        assert ours["o_collisions"] == want["o_collisions"], where
        assert ours["avg_agents_density"] == pytest.approx(want["avg_agents_density"], rel=1e-12), where
        # The same episode again gives the same actions (per-episode sampling streams).
        again, actions2 = sf.run_episode(env, policy, record_actions=True)
        assert np.array_equal(actions, actions2), where


def test_srmt_refuses_an_environment_it_cannot_see(source_dir):
    policy = sf.SrmtPolicy(source_dir / BC)
    env = sf.Env(map_name="validation-mazes-seed-000", num_agents=4, seed=0)  # default obs
    env.reset()
    with pytest.raises(ValueError, match="observation_type='srmt'"):
        policy.act(env)
    with pytest.raises(Exception, match="cannot open|No such|does not exist"):
        sf.SrmtPolicy("/nonexistent/w.safetensors")


@pytest.mark.parametrize("name", ["pibt", "follower-planner", "shortest-path"])
def test_a_baseline_acts_alike_on_the_env_and_on_a_pogema_state(name):
    env = sf.Env(map_name="validation-random-seed-001", num_agents=16, seed=3, on_target="restart",
                 collision_system="soft", max_episode_steps=64)
    env.reset()
    a, b = sf.BaselinePolicy(name), sf.BaselinePolicy(name)
    a.reset(3)
    b.reset(3)
    for _ in range(20):
        acts = a.act(env)
        state = b.act_on_state(env._core.map, env.get_agents_xy(ignore_borders=True),
                               env.get_targets_xy(ignore_borders=True),
                               collision_system="soft", obs_radius=5)
        assert np.array_equal(acts, state)
        env.step(acts)
    metrics = sf.run_episode(env, sf.BaselinePolicy(name))
    assert metrics["goals_reached"] > 0


def test_the_lmapf_runner_writes_the_published_layout(tmp_path):
    result = sf.run_lmapf("mazes", tmp_path, baseline="pibt", limit=1, threads=2,
                          method="pibt-from-python")
    with open(tmp_path / "02-mazes" / "pibt-from-python.json") as f:
        rows = json.load(f)
    assert len(rows) == len(sf.lmapf_instances("mazes", limit=1))
    assert all(r["algorithm"] == "pibt-from-python" for r in rows)
    assert all("avg_throughput" in r["metrics"] for r in rows)
    assert "Mazes" in result["log"]
    with pytest.raises(ValueError, match="one of baseline or checkpoint"):
        sf.run_lmapf("mazes", tmp_path)


def test_the_packaged_torch_module_loads_a_shipped_checkpoint(source_dir):
    torch = pytest.importorskip("torch")
    from srmt_fleet import torch_srmt
    weights, meta = torch_srmt.read_safetensors(str(source_dir / BC))
    model = torch_srmt.ActorCritic(json.loads(meta["srmt_model_config"]))
    missing, unexpected = model.load_state_dict({k: torch.from_numpy(np.array(v)) for k, v in weights.items()},
                                                strict=False)
    assert not unexpected
    n_model = sum(p.numel() for p in model.parameters())
    assert n_model == sum(np.array(v).size for k, v in weights.items() if k not in missing)
