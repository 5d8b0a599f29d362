"""A multi-agent environment with the PettingZoo *parallel* API's shape, over the C++ simulator.

It does not import PettingZoo or Gymnasium (neither is a Debian package): spaces are the small
:class:`Box` below, with ``low``, ``high``, ``shape``, ``dtype``, ``sample()`` and
``contains()``; wrap them in ``gymnasium.spaces.Box(space.low, space.high)`` if you have it.

Agents are ``"uv_0"`` ... ``"uv_{N-1}"``. Every step each agent gives the displacement D of
eq. 1 (m/s, world frame; the simulator caps |D| at uvs.max_speed_mps and keeps the UV in the
world box). A UV that fails (faults) is terminated and leaves ``agents``.

Observation of one agent (float32, relative positions in m, nearest first, zero-padded):

====================  =====================================================================
index                 meaning
====================  =====================================================================
0:3                   gateway - own position
3:6                   station - own position
6                     own load / C_max
7                     1 if linked to the gateway directly (in range and not blocked)
8 : 8+4K              K nearest UVs heard: (relative position x, y, z, 1) each
8+4K : 8+4K+5T        T nearest targets with load: (relative position, remaining / C_max, 1)
8+4K+5T : +4          nearest sensed obstacle point: (relative position, 1)
====================  =====================================================================

Rewards of agent i in a step (``reward_weights`` changes the three weights):

- ``delivered`` x (load i unloaded at the station this step) / C_max,
- minus ``collision`` if its body entered a collision (an obstacle, or another UV) this step,
- minus ``disconnected`` if it has no route to the gateway over the real links.

A step of the environment is a step of the simulator cut in two: ``reset()`` and every
``step()`` end with the first half of the next simulator step (targets due appear, every UV
observes: ``Simulator.begin_step()``), so the observations, hop counts and links returned are
the state after the move, the one the next actions act on. ``step(actions)`` then runs the
rest of that step with the actions (``Simulator.finish_step()``). The episode starts at t = 0.
``reset()`` without a seed replays the scenario's seed.

All agents terminate when the mission completes (scenario completion rule) and are
truncated when it times out (time.timeout_s) or after ``max_steps``.
"""

from __future__ import annotations

import numpy as np

from . import Simulator  # through the package: loads the extension as `import vmcs` users get it


class Box:
    """A box of real vectors (Gymnasium's Box, without Gymnasium)."""

    def __init__(self, low, high, shape, dtype=np.float32):
        self.shape = tuple(shape)
        self.dtype = np.dtype(dtype)
        self.low = np.broadcast_to(np.asarray(low, dtype=self.dtype), self.shape).copy()
        self.high = np.broadcast_to(np.asarray(high, dtype=self.dtype), self.shape).copy()

    def sample(self, rng: np.random.Generator | None = None):
        """A uniform draw (infinite bounds: a standard normal there); pass a seeded ``rng``."""
        rng = rng if rng is not None else np.random.default_rng()
        finite = np.isfinite(self.low) & np.isfinite(self.high)
        x = rng.standard_normal(self.shape)
        x[finite] = rng.uniform(self.low[finite], self.high[finite])
        return x.astype(self.dtype)

    def contains(self, x) -> bool:
        x = np.asarray(x)
        return x.shape == self.shape and bool(np.all(x >= self.low) and np.all(x <= self.high))

    def __repr__(self):
        return f"Box({self.low.min()}, {self.high.max()}, {self.shape}, {self.dtype})"


class ParallelEnv:
    """The vmcs mission as a PettingZoo-style parallel environment (see the module doc)."""

    metadata = {"name": "vmcs_parallel_v0", "render_modes": []}

    def __init__(self, scenario, neighbors: int = 4, targets: int = 4, max_steps: int | None = None,
                 reward_weights: dict | None = None):
        for name, v, lo in (("neighbors", neighbors, 0), ("targets", targets, 0)):
            if not isinstance(v, (int, np.integer)) or v < lo:
                raise ValueError(f"ParallelEnv: {name}: expected an integer >= {lo}, got {v!r}")
        if max_steps is not None and (not isinstance(max_steps, (int, np.integer)) or max_steps < 1):
            raise ValueError(f"ParallelEnv: max_steps: expected None or an integer >= 1, got {max_steps!r}")
        self.scenario = scenario
        self.k, self.t = int(neighbors), int(targets)
        self.max_steps = max_steps
        self.weights = {"delivered": 10.0, "collision": 0.1, "disconnected": 0.001}
        if reward_weights:
            unknown = set(reward_weights) - set(self.weights)
            if unknown:
                raise ValueError(f"reward_weights: expected keys {sorted(self.weights)}, got {sorted(unknown)}")
            self.weights.update(reward_weights)
        self._sim = Simulator(scenario, actions=True)
        n = self._sim.num_uvs
        self.possible_agents = [f"uv_{i}" for i in range(n)]
        self.agents: list[str] = []
        self.capacity = float(self._sim.scenario.get("uvs.capacity"))
        self.max_speed = float(self._sim.scenario.get("uvs.max_speed_mps"))
        self.obs_dim = 8 + 4 * self.k + 5 * self.t + 4
        self._obs_space = Box(-np.inf, np.inf, (self.obs_dim,))
        self._act_space = Box(-self.max_speed, self.max_speed, (3,))

    # -- spaces
    def observation_space(self, agent: str) -> Box:
        return self._obs_space

    def action_space(self, agent: str) -> Box:
        return self._act_space

    @property
    def num_agents(self) -> int:
        return len(self.agents)

    @property
    def max_num_agents(self) -> int:
        return len(self.possible_agents)

    @property
    def simulator(self) -> Simulator:
        """The simulator underneath (positions, loads, links, summary(), ...)."""
        return self._sim

    # -- the API
    def reset(self, seed: int | None = None, options: dict | None = None):
        self._sim.reset(seed)
        self.agents = list(self.possible_agents)
        self._steps = 0
        self._sim.begin_step()  # every UV observes the start state
        self._delivered = self._sim.delivered
        self._bumped = self._sim.colliding | self._sim.in_contact
        return self._observations(), {a: self._info(i) for i, a in self._indexed()}

    def step(self, actions: dict):
        if not self.agents:
            raise RuntimeError("ParallelEnv.step: every agent is done: call reset()")
        unknown = set(actions) - set(self.agents)
        if unknown:
            raise ValueError(f"step: actions: expected keys among the live agents, got {sorted(unknown)}")
        n = self._sim.num_uvs
        act = np.zeros((n, 3))
        for i, a in self._indexed():
            if a in actions:
                x = np.asarray(actions[a], dtype=float)
                if x.shape != (3,):
                    raise ValueError(f"step: actions[{a!r}]: expected shape (3,) (a displacement in m/s), got {x.shape}")
                act[i] = np.clip(x, -self.max_speed, self.max_speed)
        done = self._sim.finish_step(act)
        if not done:
            self._sim.begin_step()  # the observations after the move
        self._steps += 1
        delivered = self._sim.delivered
        bumped = self._sim.colliding | self._sim.in_contact
        hops = self._sim.hop_counts
        failed = self._sim.failed
        w = self.weights
        rewards, terms, truncs, infos = {}, {}, {}, {}
        completed = done and self._sim.summary()["end_reason"] == "completed"
        truncated = (done and not completed) or (self.max_steps is not None and self._steps >= self.max_steps)
        obs = self._observations()
        for i, a in self._indexed():
            r = w["delivered"] * (delivered[i] - self._delivered[i]) / self.capacity
            if bumped[i] and not self._bumped[i]:
                r -= w["collision"]
            if hops[i] < 0:
                r -= w["disconnected"]
            rewards[a] = float(r)
            terms[a] = bool(completed or failed[i])
            truncs[a] = bool(truncated and not terms[a])
            infos[a] = self._info(i)
        self._delivered, self._bumped = delivered, bumped
        self.agents = [a for a in self.agents if not (terms[a] or truncs[a])]
        return obs, rewards, terms, truncs, infos

    def state(self) -> np.ndarray:
        """The global state: every UV's position and load / C_max, shape (N, 4)."""
        return np.hstack([self._sim.positions, (self._sim.loads / self.capacity)[:, None]])

    def render(self):
        return None

    def close(self):
        pass

    # -- helpers
    def _indexed(self):
        return [(int(a.split("_")[1]), a) for a in self.agents]

    def _info(self, i: int) -> dict:
        return {"position": self._sim.positions[i], "load": float(self._sim.loads[i]),
                "hop_count": int(self._sim.hop_counts[i])}

    def _observations(self) -> dict:
        out = {}
        linked = self._sim.gateway_links
        for i, a in self._indexed():
            o = self._sim.observation(i)
            p = o["position"]
            v = np.zeros(self.obs_dim, dtype=np.float32)
            v[0:3] = o["gateway"] - p
            v[3:6] = o["station"] - p
            v[6] = o["load"] / self.capacity
            v[7] = 1.0 if linked[i] else 0.0
            base = 8
            nb = o["neighbor_positions"] - p
            for j, k in enumerate(np.argsort((nb ** 2).sum(axis=1))[: self.k]):
                v[base + 4 * j: base + 4 * j + 3] = nb[k]
                v[base + 4 * j + 3] = 1.0
            base += 4 * self.k
            tg = o["target_positions"] - p
            for j, k in enumerate(np.argsort((tg ** 2).sum(axis=1))[: self.t]):
                v[base + 5 * j: base + 5 * j + 3] = tg[k]
                v[base + 5 * j + 3] = o["target_remaining"][k] / self.capacity
                v[base + 5 * j + 4] = 1.0
            base += 5 * self.t
            ob = o["obstacle_points"] - p
            if len(ob):
                k = int(np.argmin((ob ** 2).sum(axis=1)))
                v[base: base + 3] = ob[k]
                v[base + 3] = 1.0
            out[a] = v
        return out
