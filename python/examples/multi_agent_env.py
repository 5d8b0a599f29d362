"""A random and a scripted policy in the vmcs multi-agent environment, for a few seeds.

    PYTHONPATH=build/python python3 python/examples/multi_agent_env.py [--seeds 3] [--uvs 6]

Trains nothing: it shows the PettingZoo-parallel loop (reset, step with one action per live
agent, until every agent is done) and what the rewards add up to for two policies.
"""

import argparse

import numpy as np
import vmcs
from vmcs.env import ParallelEnv


def scripted(env: ParallelEnv, obs: np.ndarray) -> np.ndarray:
    """Nearest target with load while not full, else the station (reads the observation vector)."""
    load = obs[6]
    tgt = 8 + 4 * env.k  # first target slot: relative position, remaining, present
    goal = obs[3:6]  # the station
    if load < 1.0 and obs[tgt + 4] > 0.5:
        goal = obs[tgt:tgt + 3]
    n = float(np.linalg.norm(goal))
    return np.zeros(3) if n < 1e-6 else goal / n * env.max_speed


def episode(env: ParallelEnv, policy: str, seed: int) -> dict:
    rng = np.random.default_rng(seed)
    obs, _ = env.reset(seed=seed)
    total = {a: 0.0 for a in env.possible_agents}
    steps = 0
    while env.agents:
        if policy == "random":
            actions = {a: env.action_space(a).sample(rng) for a in env.agents}
        else:
            actions = {a: scripted(env, obs[a]) for a in env.agents}
        obs, rewards, terms, truncs, _ = env.step(actions)
        for a, r in rewards.items():
            total[a] += r
        steps += 1
    s = env.simulator.summary()
    return {"policy": policy, "seed": seed, "steps": steps, "return": sum(total.values()),
            "delivered": s["delivered_load"], "total_load": s["total_load"], "end": s["end_reason"]}


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--seeds", type=int, default=3)
    ap.add_argument("--uvs", type=int, default=6)
    ap.add_argument("--timeout", type=float, default=20.0, help="simulated seconds per episode")
    a = ap.parse_args()
    s = vmcs.Scenario()
    s.uvs.count = a.uvs
    s.time.timeout_s = a.timeout
    env = ParallelEnv(s)
    print(f"{len(env.possible_agents)} agents, observation {env.observation_space('uv_0').shape}, "
          f"action {env.action_space('uv_0')}")
    for policy in ("random", "scripted"):
        for seed in range(1, a.seeds + 1):
            r = episode(env, policy, seed)
            print(f"  {r['policy']:8s} seed {r['seed']}: {r['steps']:5d} steps, return {r['return']:8.2f}, "
                  f"delivered {r['delivered']:7.1f} of {r['total_load']:7.1f} ({r['end']})")


if __name__ == "__main__":
    main()
