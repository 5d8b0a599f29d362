"""Stepping overhead from Python: ``python3 -m vmcs.bench`` (docs/python.md has the figures).

Measures, for N UVs in the default scenario (open space, batch mission, a fixed number of
simulated seconds):

1. ``cpp``: the C++ scheme run by ``Simulator.run()`` (no Python in the loop), the reference;
2. ``python-stepping``: the C++ scheme, ``Simulator.step()`` called from Python every step,
   reading positions and loads each step (what a notebook loop does);
3. ``python-agent``: a pure-Python agent per UV (:class:`vmcs.agents.GreedyAgent`);
4. ``python-vmcs``: the paper's VMCS in Python over vmcs.potentials (PaperVmcsAgent).

For 3 and 4 it reports the cost of one UV-decision: the wall time the Python calls took
(observation objects and conversions included) per decision, and the whole step's extra
time over (1) per UV-decision. Times are wall clock on this machine: use the medians.
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
import time

import vmcs
from vmcs.agents import GreedyAgent, PaperVmcsAgent


def _scenario(uvs: int, seconds: float, seed: int) -> vmcs.Scenario:
    s = vmcs.Scenario()
    s.set("uvs.count", uvs)
    s.set("mission.targets", max(5, uvs // 2))
    s.set("time.timeout_s", seconds)
    s.set("mission.completion", "targets_empty")
    s.set("seed", seed)
    return s


def _case(name: str, scenario: vmcs.Scenario, agent=None, python_loop=False) -> dict:
    sim = vmcs.Simulator(scenario, agent=agent)
    t0 = time.perf_counter()
    if python_loop or agent is not None:
        while not sim.step():
            if python_loop:
                _ = sim.positions, sim.loads
    else:
        sim.run()
    wall = time.perf_counter() - t0
    row = {"case": name, "uvs": sim.num_uvs, "sim_s": sim.time, "steps": sim.steps, "wall_s": wall,
           "real_time_factor": sim.time / wall if wall > 0 else None}
    st = sim.decision_stats
    if st is not None:
        row["decisions"] = st["decisions"]
        row["us_per_decision_in_python"] = st["us_per_decision"]
    return row


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python3 -m vmcs.bench", description=__doc__.split("\n\n")[0])
    ap.add_argument("--uvs", type=int, default=50, help="UVs (default 50)")
    ap.add_argument("--seconds", type=float, default=10.0, help="simulated seconds per run (default 10)")
    ap.add_argument("--repeat", type=int, default=3, help="runs per case; medians are reported (default 3)")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--json", help="also write the rows and medians to this file")
    a = ap.parse_args(argv)
    if a.uvs < 1 or a.seconds <= 0 or a.repeat < 1:
        print("vmcs.bench: --uvs, --seconds and --repeat must be positive", file=sys.stderr)
        return 2
    s = _scenario(a.uvs, a.seconds, a.seed)
    cases = [("cpp", None, False), ("python-stepping", None, True), ("python-agent", GreedyAgent, False),
             ("python-vmcs", PaperVmcsAgent, False)]
    rows, medians = [], {}
    for name, agent, loop in cases:
        runs = []
        for r in range(a.repeat):
            row = _case(name, s, agent, loop)
            row["repeat"] = r
            runs.append(row)
            print(f"  {name:16s} run {r + 1}/{a.repeat}: {row['sim_s']:.2f} s simulated in {row['wall_s']:.3f} s "
                  f"({row['real_time_factor']:.0f}x real time)", file=sys.stderr, flush=True)
        rows += runs
        m = {"wall_s": statistics.median(x["wall_s"] for x in runs)}
        m["real_time_factor"] = runs[0]["sim_s"] / m["wall_s"]
        if "decisions" in runs[0]:
            m["decisions"] = runs[0]["decisions"]
            m["us_per_decision_in_python"] = statistics.median(x["us_per_decision_in_python"] for x in runs)
        medians[name] = m
    base = medians["cpp"]["wall_s"]
    for name in ("python-agent", "python-vmcs"):
        m = medians[name]
        m["us_per_decision_over_cpp"] = 1e6 * (m["wall_s"] - base) / m["decisions"]
    print(f"vmcs.bench: {a.uvs} UVs, {a.seconds:g} s simulated, median of {a.repeat} (wall clock)")
    print(f"  {'case':16s} {'real time x':>12s} {'us/decision in Python':>22s} {'us/decision over C++':>21s}")
    for name, m in medians.items():
        pd = f"{m['us_per_decision_in_python']:.1f}" if "us_per_decision_in_python" in m else "-"
        od = f"{m['us_per_decision_over_cpp']:.1f}" if "us_per_decision_over_cpp" in m else "-"
        print(f"  {name:16s} {m['real_time_factor']:12.0f} {pd:>22s} {od:>21s}")
    if a.json:
        with open(a.json, "w", encoding="utf-8") as f:
            json.dump({"uvs": a.uvs, "seconds": a.seconds, "repeat": a.repeat, "rows": rows, "medians": medians}, f,
                      indent=2)
    return 0


if __name__ == "__main__":
    sys.exit(main())
