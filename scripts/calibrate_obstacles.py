#!/usr/bin/env python3
"""Calibrate vmcs.obstacle_horizon_s (docs/calibration.md, "Obstacle horizon").

Runs docs/calibration/obstacle-horizon.yaml (forest, urban, boxes) and
obstacle-horizon-real.yaml (the real indoor map) through `vmcs sweep` on seeds disjoint from
every reported experiment, then prints per value the completed missions and obstacle
collisions, and the value the objective picks: the most completed missions over all 80 runs of
a value among the safe values: no obstacle collision in any run, and in every run a minimum
obstacle clearance of more than half the UV's body radius.

  scripts/calibrate_obstacles.py [--vmcs build/bin/vmcs] [--work DIR] [--reuse]
"""
import argparse
import collections
import json
import os
import subprocess
import sys

root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--vmcs", default=os.path.join(root, "build", "bin", "vmcs"), help="the vmcs binary")
    ap.add_argument("--work", default="calibration-obstacles", help="folder for the sweeps' JSON lines")
    ap.add_argument("--reuse", action="store_true", help="read the JSON lines already in --work")
    a = ap.parse_args()
    os.makedirs(a.work, exist_ok=True)
    rows = []
    for name in ("obstacle-horizon", "obstacle-horizon-real"):
        out = os.path.join(a.work, name + ".jsonl")
        if not a.reuse:
            if os.path.exists(out):
                os.remove(out)  # written by this script
            subprocess.run([a.vmcs, "sweep", os.path.join(root, "docs", "calibration", name + ".yaml"), "-o", out,
                            "-q", "-j", str(os.cpu_count() or 1)], check=True, stdout=subprocess.DEVNULL)
        with open(out) as f:
            rows += [json.loads(line) for line in f if line.strip()]
    cells = collections.defaultdict(list)
    for r in rows:
        world = os.path.basename(str(r["params"].get("world.map", "ecmrv4_withfree.ot (real)")))
        cells[(r["params"]["vmcs.obstacle_horizon_s"], world)].append(r)
    values = sorted({v for v, _ in cells})
    worlds = sorted({w for _, w in cells})
    radius = {w: (0.2 if "real" in w else 0.5) for w in worlds}  # uvs.body_radius_m of the two base scenarios
    print("| t_o (s) | " + " | ".join(worlds) + " | completed, all | obstacle collisions, all | runs within r/2 |")
    print("|---|" + "---|" * (len(worlds) + 3))
    score = {}
    for v in values:
        done = [sum(1 for r in cells[(v, w)] if r["completed"]) for w in worlds]
        runs = [len(cells[(v, w)]) for w in worlds]
        col = sum(r["collisions"] for w in worlds for r in cells[(v, w)])
        # Clearance margin: a run whose closest approach is within half the body radius counts as unsafe.
        tight = sum(1 for w in worlds for r in cells[(v, w)]
                    if r["min_obstacle_clearance_m"] is not None and r["min_obstacle_clearance_m"] <= 0.5 * radius[w])
        score[v] = (sum(done), col + tight, tight)
        label = f"{v:g}" + (" (= D_c)" if v == 0 else "")
        print(f"| {label} | " + " | ".join(f"{d}/{n}" for d, n in zip(done, runs)) + f" | {sum(done)}/{sum(runs)} | {col} | {score[v][2]} |")
    safe = [v for v in values if score[v][1] == 0]
    if not safe:
        print("\nno value without collisions", file=sys.stderr)
        return 1
    pick = max(safe, key=lambda v: (score[v][0], -v))  # ties: the shorter horizon
    print(f"\nObjective: most completed missions among the safe values: t_o = {pick:g} s "
          f"({score[pick][0]} completed).")
    return 0


if __name__ == "__main__":
    sys.exit(main())
