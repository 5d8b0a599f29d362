"""The PettingZoo-shaped parallel environment: API shape, rewards, episodes, and the example."""

import subprocess
import sys

import numpy as np
import pytest
import vmcs
from vmcs.env import Box, ParallelEnv


def small(uvs=4, timeout=8.0):
    s = vmcs.Scenario()
    s.uvs.count = uvs
    s.time.timeout_s = timeout
    return s


def test_reset_and_step_have_the_parallel_api_shape():
    env = ParallelEnv(small())
    assert env.possible_agents == ["uv_0", "uv_1", "uv_2", "uv_3"] and env.agents == []
    obs, infos = env.reset(seed=3)
    assert env.agents == env.possible_agents and set(obs) == set(infos) == set(env.agents)
    space = env.observation_space("uv_0")
    assert isinstance(space, Box) and space.shape == (8 + 4 * 4 + 5 * 4 + 4,)
    for a, o in obs.items():
        assert o.dtype == np.float32 and space.contains(o)
    act = env.action_space("uv_0")
    assert act.shape == (3,) and act.high[0] == env.max_speed
    rng = np.random.default_rng(0)
    obs, rewards, terms, truncs, infos = env.step({a: act.sample(rng) for a in env.agents})
    for d in (obs, rewards, terms, truncs, infos):
        assert set(d) == set(env.possible_agents)
    assert all(isinstance(r, float) for r in rewards.values())
    assert not any(terms.values()) and not any(truncs.values())
    assert env.state().shape == (4, 4)
    with pytest.raises(ValueError, match="reward_weights"):
        ParallelEnv(small(), reward_weights={"speed": 1})


def test_the_same_seed_and_actions_give_the_same_episode():
    def run():
        env = ParallelEnv(small(timeout=3.0))
        obs, _ = env.reset(seed=9)
        rng = np.random.default_rng(1)
        trace = []
        while env.agents:
            obs, rewards, *_ = env.step({a: env.action_space(a).sample(rng) for a in env.agents})
            trace.append((sorted(rewards.items()), [o.tobytes() for o in obs.values()]))
        return trace

    assert run() == run()


def test_delivering_is_rewarded_and_the_episode_ends_for_everyone():
    env = ParallelEnv(small(uvs=1, timeout=30.0), reward_weights={"collision": 0.0, "disconnected": 0.0})
    obs, _ = env.reset(seed=1)
    total, steps = 0.0, 0
    tgt = 8 + 4 * env.k
    while env.agents:
        o = obs["uv_0"]
        goal = o[tgt:tgt + 3] if (o[6] < 1.0 and o[tgt + 4] > 0) else o[3:6]
        n = np.linalg.norm(goal)
        obs, rewards, terms, truncs, _ = env.step({"uv_0": goal / n * env.max_speed if n > 1e-6 else np.zeros(3)})
        total += rewards["uv_0"]
        steps += 1
    s = env.simulator.summary()
    assert s["delivered_load"] > 0
    assert total == pytest.approx(env.weights["delivered"] * s["delivered_load"] / env.capacity)
    assert terms["uv_0"] == (s["end_reason"] == "completed") and truncs["uv_0"] != terms["uv_0"]


def test_max_steps_truncates():
    env = ParallelEnv(small(), max_steps=5)
    env.reset(seed=2)
    for _ in range(5):
        _, _, terms, truncs, _ = env.step({a: np.zeros(3) for a in env.agents})
    assert all(truncs.values()) and not any(terms.values()) and env.agents == []


def test_the_example_runs_a_random_and_a_scripted_policy(source):
    p = subprocess.run([sys.executable, str(source / "python/examples/multi_agent_env.py"), "--seeds", "2",
                        "--uvs", "3", "--timeout", "10"], capture_output=True, text=True, timeout=300)
    assert p.returncode == 0, p.stderr
    lines = [x for x in p.stdout.splitlines() if "seed" in x]
    assert len(lines) == 4 and sum("random" in x for x in lines) == 2 and sum("scripted" in x for x in lines) == 2
