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


def test_observations_are_the_state_after_the_move():
    env = ParallelEnv(small())
    obs, _ = env.reset(seed=1)
    sim = env.simulator
    assert sim.time == 0.0
    for i, a in enumerate(env.agents):
        assert np.allclose(obs[a][0:3], sim.gateway - sim.positions[i], atol=1e-4)
    obs, *_ = env.step({a: np.array([5.0, 0.0, 0.0]) for a in env.agents})
    for i, a in enumerate(env.agents):  # float32 of gateway - (the position after the move)
        assert np.allclose(obs[a][0:3], sim.gateway - sim.positions[i], atol=1e-4)
    with pytest.raises(ValueError, match="expected keys among the live agents, got \\['uv_9'\\]"):
        env.step({"uv_9": np.zeros(3)})
    with pytest.raises(ValueError, match=r"actions\['uv_0'\]: expected shape \(3,\)"):
        env.step({"uv_0": np.zeros(2)})
    with pytest.raises(ValueError, match="neighbors: expected an integer >= 0, got -1"):
        ParallelEnv(small(), neighbors=-1)


def test_contacts_and_disconnection_are_penalised_and_a_failed_uv_leaves():
    s = small(uvs=3, timeout=6.0)
    s["faults.failures_at_s"] = {"2": 0.5}
    env = ParallelEnv(s, reward_weights={"delivered": 0.0, "collision": 1.0, "disconnected": 0.25})
    env.reset(seed=1)
    sim = env.simulator
    bumped = disconnected = 0
    uv2_ended = None
    for k in range(300):  # UV 0 flies into UV 1, then far away from everyone
        p = sim.positions
        acts = {a: np.zeros(3) for a in env.agents}
        goal = p[1] if k < 100 else np.array([p[0][0], 99.0, p[0][2]])
        d = goal - p[0]
        acts["uv_0"] = 20.0 * d / max(np.linalg.norm(d), 1e-9)
        was_in_contact = bool(sim.in_contact[0])
        _, rewards, terms, truncs, _ = env.step(acts)
        entered = bool(sim.in_contact[0] or sim.colliding[0]) and not was_in_contact
        lost = sim.hop_counts[0] < 0
        assert rewards["uv_0"] == pytest.approx(-1.0 * entered - 0.25 * lost)
        bumped += entered
        disconnected += lost
        if "uv_2" in terms and uv2_ended is None and (terms["uv_2"] or truncs["uv_2"]):
            uv2_ended = (sim.time, terms["uv_2"], truncs["uv_2"])
    assert bumped >= 1 and disconnected >= 1
    assert uv2_ended is not None and uv2_ended[1] and not uv2_ended[2] and 0.5 <= uv2_ended[0] < 0.6
    assert env.agents == ["uv_0", "uv_1"]


def test_the_same_seed_and_actions_give_the_same_episode():
    env2 = ParallelEnv(small(timeout=3.0))

    def run(env=None):
        env = env or ParallelEnv(small(timeout=3.0))
        obs, _ = env.reset(seed=9)
        rng = np.random.default_rng(1)
        trace = []
        while env.agents:
            obs, rewards, *_ = env.step({a: env.action_space(a).sample(rng) for a in env.agents})
            trace.append((sorted(rewards.items()), [o.tobytes() for o in obs.values()]))
        return trace

    assert run() == run() == run(env2) == run(env2)  # also one environment reset twice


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
