"""Agents written in Python (:class:`vmcs.Agent`): a reference and an example.

- :class:`PaperVmcsAgent` is the paper's VMCS (eq. 1-8) for a UV that hears no other UV,
  written in Python over the library's potentials (:mod:`vmcs.potentials`). For one UV it
  flies the C++ scheme's trajectory exactly (tests/python/test_agents.py holds it to that).
  It leaves out Algorithm 1 (with no neighbour the next-hop set stays {gateway}) and the
  escapes beyond the paper, so with several UVs it is not the C++ scheme.
- :class:`GreedyAgent` is a scripted policy: to the nearest target with load while it has
  room, then home to the station.
"""

from __future__ import annotations

import numpy as np

from . import Agent, potentials


class PaperVmcsAgent(Agent):
    """Paper VMCS for one UV in Python: eq. 3-4 (obstacles and UVs within D_c), eq. 5-7
    (targets within D_m; a full UV ignores them; an idle UV with load heads home), eq. 8
    (towards the gateway), eq. 2 and the move mapping eq. 1."""

    name = "vmcs-python"

    def __init__(self, uv, mission):
        super().__init__(uv, mission)
        self.options = potentials.vmcs_options(mission.scenario)
        if self.options.escape:
            raise ValueError(f"PaperVmcsAgent: vmcs.escape: expected [] (the paper's scheme), got {self.options.escape}")
        self.p = self.options.potentials

    def decide(self, obs):
        p, o = self.p, self.options
        pos = obs.position
        fc = potentials.collision(pos, obs.obstacle_points, obs.obstacle_weights, p)  # eq. 4
        for q in obs.neighbor_positions:  # eq. 3 for the UVs heard (zero beyond D_c)
            fc = fc + potentials.collision_term(pos, q, p)
        full = o.full_ignores_targets and obs.load >= obs.capacity * (1.0 - 1e-12)
        fm = np.zeros(3)
        idle = True
        dm2 = p.mission_range * p.mission_range
        if not full:
            for t, r in zip(obs.target_positions, obs.target_remaining):
                d = t - pos
                if r > 0.0 and float(d @ d) < dm2:
                    idle = False
                    fm = fm + potentials.mission_term(pos, t, p)  # eq. 5
        station_load = obs.capacity if (o.return_when_idle and idle and obs.load > 0.0) else obs.load
        fs = potentials.station(pos, obs.station, station_load, obs.capacity, p)  # eq. 6
        fn = potentials.network(pos, [obs.gateway], p)  # eq. 8, H = {gateway}
        a = potentials.total(fc, fm + fs, fn, p)  # eq. 2 (F_m = eq. 7)
        return potentials.move_velocity(a, o.max_speed, o.deadband)  # eq. 1


class GreedyAgent(Agent):
    """Flies at full speed to the nearest target with load while it has room, else to the
    station (a scripted baseline with no potentials: it ignores obstacles and the network)."""

    name = "greedy-python"

    def __init__(self, uv, mission):
        super().__init__(uv, mission)
        self.speed = float(mission.scenario.get("uvs.max_speed_mps"))

    def decide(self, obs):
        pos = obs.position
        goal = obs.station
        if obs.load < obs.capacity:
            t = obs.target_positions
            if len(t):
                goal = t[int(np.argmin(((t - pos) ** 2).sum(axis=1)))]
            elif obs.load <= 0.0:
                return np.zeros(3)
        d = goal - pos
        n = float(np.linalg.norm(d))
        return np.zeros(3) if n < 1e-9 else d * (min(self.speed, n / self.mission.dt) / n)
