#!/usr/bin/env python3
"""Calibrate a setting the paper does not have on the cluttered worlds (docs/calibration.md).

Studies (--study):
  obstacle-horizon  vmcs.obstacle_horizon_s, plain vmcs ("Obstacle horizon")
  geodesic-cell     vmcs.geodesic_cell_radii, vmcs-geodesic and vmcs-geodesic-yield
                    ("Geodesic cell")

Each runs docs/calibration/STUDY.yaml (forest, urban, boxes) and STUDY-real.yaml (the real
indoor map) through `vmcs sweep` on seeds disjoint from every reported experiment (checked:
the run seeds of docs/experiments/*.yaml are listed with `vmcs sweep --list`), then prints per
value the completed missions and obstacle collisions, and the value the objective picks: the
most completed missions over all runs of a value among the safe values: no obstacle
collision in any run, and in every run a minimum obstacle clearance of more than half the UV's
body radius. Ties: the study's tie-break (obstacle-horizon: the shorter horizon; geodesic-cell:
the larger cell, which costs less).

  scripts/calibrate_beyond.py [--study NAME] [--vmcs build/bin/vmcs] [--work DIR] [--reuse]
"""
import argparse
import collections
import glob
import json
import os
import subprocess
import sys

root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))

# study -> (swept key, column label, tie-break: larger value wins when True, label of value 0)
STUDIES = {
    "obstacle-horizon": ("vmcs.obstacle_horizon_s", "t_o (s)", False, " (= D_c)"),
    "geodesic-cell": ("vmcs.geodesic_cell_radii", "cell (body radii)", True, ""),
}


def run_seeds(vmcs, experiment):
    """The run seeds of @p experiment (`vmcs sweep --list`)."""
    out = subprocess.run([vmcs, "sweep", experiment, "--list"], check=True, capture_output=True, text=True).stdout
    return {json.loads(line)["seed"] for line in out.splitlines() if line.strip()}


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--study", choices=sorted(STUDIES), default="obstacle-horizon", help="what to calibrate")
    ap.add_argument("--vmcs", default=os.path.join(root, "build", "bin", "vmcs"), help="the vmcs binary")
    ap.add_argument("--work", default=None, help="folder for the sweeps' JSON lines (default calibration-STUDY)")
    ap.add_argument("--reuse", action="store_true", help="read the JSON lines already in --work")
    a = ap.parse_args()
    key, label, larger_wins, zero_label = STUDIES[a.study]
    work = a.work or "calibration-" + a.study
    os.makedirs(work, exist_ok=True)
    names = (a.study, a.study + "-real")
    files = [os.path.join(root, "docs", "calibration", n + ".yaml") for n in names]
    reported = set()
    for e in sorted(glob.glob(os.path.join(root, "docs", "experiments", "*.yaml"))):
        reported |= run_seeds(a.vmcs, e)
    mine = set()
    for f in files:
        mine |= run_seeds(a.vmcs, f)
    shared = mine & reported
    print(f"run seeds: {len(mine)} in this study, {len(reported)} in docs/experiments, {len(shared)} shared")
    if shared:
        print("the calibration seeds must be disjoint from the reported ones", file=sys.stderr)
        return 1
    rows = []
    for name, path in zip(names, files):
        out = os.path.join(work, name + ".jsonl")
        if not a.reuse:
            if os.path.exists(out):
                os.remove(out)  # written by this script
            subprocess.run([a.vmcs, "sweep", path, "-o", out, "-q", "-j", str(os.cpu_count() or 1)], check=True,
                           stdout=subprocess.DEVNULL)
        if not os.path.exists(out):
            print(f"calibrate_beyond.py: {out}: no JSON lines to reuse (run without --reuse)", file=sys.stderr)
            return 2
        with open(out) as f:
            rows += [r for r in (json.loads(line) for line in f if line.strip()) if not r.get("failed")]
    cells = collections.defaultdict(list)
    for r in rows:
        world = os.path.basename(str(r["params"].get("world.map", "ecmrv4_withfree.ot (real)")))
        cells[(r["params"][key], world)].append(r)
    values = sorted({v for v, _ in cells})
    worlds = sorted({w for _, w in cells})
    schemes = sorted({r["scheme"] for r in rows})
    radius = {w: (0.2 if "real" in w else 0.5) for w in worlds}  # uvs.body_radius_m of the two base scenarios
    print(f"schemes: {', '.join(schemes)}\n")
    print(f"| {label} | " + " | ".join(worlds) + " | completed, all | obstacle collisions, all | runs within r/2 |")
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
        text = f"{v:g}" + (zero_label if v == 0 else "")
        print(f"| {text} | " + " | ".join(f"{d}/{n}" for d, n in zip(done, runs)) +
              f" | {sum(done)}/{sum(runs)} | {col} | {score[v][2]} |")
    safe = [v for v in values if score[v][1] == 0]
    if not safe:
        print("\nno value without collisions", file=sys.stderr)
        return 1
    pick = max(safe, key=lambda v: (score[v][0], v if larger_wins else -v))
    print(f"\nObjective: most completed missions among the safe values: {key} = {pick:g} "
          f"({score[pick][0]} completed).")
    return 0


if __name__ == "__main__":
    sys.exit(main())
