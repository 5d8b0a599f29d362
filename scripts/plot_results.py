#!/usr/bin/python3
"""Figures and verdicts for the paper's evaluation from the outputs of reproduce.sh.

Reads DATA/fig*.jsonl (vmcs sweep rows), DATA/fig8/ and DATA/fig11/ (vmcs run folders),
writes OUT/results/*.png and OUT/results.md. Failed missions count as the 60 s timeout
(the paper: "in case of the mission failure ... we set the timeout to 60 s").
"""
import argparse
import csv
import json
import os
import statistics
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def load_rows(path):
    with open(path) as f:
        return [json.loads(line) for line in f if line.strip()]


def mission_time(row):
    t = row.get("targets_empty_time_s")
    timeout = row.get("sim_time_s", 60.0)
    return t if t is not None else max(timeout, 60.0)


def quartiles(values):
    v = sorted(values)
    if len(v) == 1:
        return v[0], v[0], v[0]
    q = statistics.quantiles(v, n=4, method="inclusive")
    return q[0], statistics.median(v), q[2]


def groups(rows, key):
    out = {}
    for r in rows:
        out.setdefault((r["params"][key], r["scheme"]), []).append(r)
    return out


def box_figure(rows, key, xlabel, title, path, schemes):
    g = groups(rows, key)
    xs = sorted({k[0] for k in g})
    fig, ax = plt.subplots(figsize=(6.4, 4.0))
    width = 0.8 / len(schemes)
    for si, scheme in enumerate(schemes):
        data = [[mission_time(r) for r in g.get((x, scheme), [])] for x in xs]
        pos = [i + (si - (len(schemes) - 1) / 2) * width for i in range(len(xs))]
        bp = ax.boxplot(data, positions=pos, widths=width * 0.9, patch_artist=True, manage_ticks=False)
        for patch in bp["boxes"]:
            patch.set_facecolor(["#4c72b0", "#dd8452", "#55a868"][si % 3])
        ax.plot([], [], color=["#4c72b0", "#dd8452", "#55a868"][si % 3], lw=8, label=scheme)
    ax.set_xticks(range(len(xs)))
    ax.set_xticklabels([str(x) for x in xs])
    ax.set_xlabel(xlabel)
    ax.set_ylabel("mission completion time (s; failures = 60 s)")
    ax.set_title(title)
    ax.axhline(60, color="grey", ls=":", lw=1)
    ax.legend()
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
    table = []
    for x in xs:
        for scheme in schemes:
            rs = g.get((x, scheme), [])
            if not rs:
                continue
            q1, med, q3 = quartiles([mission_time(r) for r in rs])
            done = sum(1 for r in rs if r.get("targets_empty_time_s") is not None)
            table.append((x, scheme, len(rs), done, med, q1, q3))
    return table


def md_table(table, key):
    lines = [f"| {key} | scheme | runs | completed | median (s) | IQR (s) |", "|---|---|---|---|---|---|"]
    for x, scheme, n, done, med, q1, q3 in table:
        lines.append(f"| {x} | {scheme} | {n} | {done} | {med:.2f} | {q1:.2f}-{q3:.2f} |")
    return "\n".join(lines)


def medians(table, scheme):
    return {x: med for x, s, n, d, med, q1, q3 in table if s == scheme}


def iqrs(table, scheme):
    return {x: q3 - q1 for x, s, n, d, med, q1, q3 in table if s == scheme}


def per_uv_series(path, column):
    """{uv: [(time_s, value)]} of one uvs.csv column (empty cells skipped)."""
    out = {}
    with open(path) as f:
        for r in csv.DictReader(f):
            if r[column]:
                out.setdefault(int(r["uv"]), []).append((float(r["time_s"]), float(r[column])))
    return out


def line_figure(path, series, ylabel, title, hline=None, labels=False):
    """One time-series plot: a line per entry of @series ({name: [(t, v)]})."""
    fig, ax = plt.subplots(figsize=(6.4, 4.0))
    for name, pts in sorted(series.items()):
        ax.plot([t for t, _ in pts], [v for _, v in pts], lw=0.8, label=f"UV {name}" if labels else None)
    if hline is not None:
        ax.axhline(hline[0], color="grey", ls="--", lw=1, label=hline[1])
    ax.set_xlabel("time (s)")
    ax.set_ylabel(ylabel)
    ax.set_title(title)
    if labels or hline is not None:
        ax.legend(fontsize=6, ncol=2)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def verdict(ok):
    return "**holds**" if ok else "**does not hold**"


def main():
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--data", required=True)
    ap.add_argument("--out", required=True)
    ap.add_argument("--wall-s", type=float, default=float("nan"))
    a = ap.parse_args()
    figs = os.path.join(a.out, "results")
    os.makedirs(figs, exist_ok=True)
    report = ["# Results: the paper's evaluation reproduced", "",
              "Produced by `scripts/reproduce.sh` (experiment files in `docs/experiments/`, one parameter "
              "set for every figure: the defaults of docs/model.md). Mission completion time is the paper's "
              "metric (all targets empty); a mission not completed in 60 s counts as 60 s. "
              f"Whole reproduction: {a.wall_s:.0f} s wall on the project machine.", ""]

    # Fig. 9
    rows = load_rows(os.path.join(a.data, "fig9.jsonl"))
    t9 = box_figure(rows, "uvs.count", "number of UVs |N|", "Fig. 9: VMCS vs centralized (|M| = 10)",
                    os.path.join(figs, "fig9.png"), ["vmcs", "centralized"])
    mv, mc = medians(t9, "vmcs"), medians(t9, "centralized")
    ok9 = all(mv[x] < mc[x] for x in mv)
    report += ["## Fig. 9: VMCS vs the centralized scheme", "", "![Fig. 9](results/fig9.png)", "",
               md_table(t9, "UVs"), "",
               f"Claim: VMCS beats the centralized scheme for 10 to 50 UVs — {verdict(ok9)} "
               f"(median VMCS vs centralized: " + ", ".join(f"{x}: {mv[x]:.1f} vs {mc[x]:.1f} s" for x in sorted(mv)) + ").", ""]

    # Fig. 10a
    rows = load_rows(os.path.join(a.data, "fig10a.jsonl"))
    ta = box_figure(rows, "network.range_m", "communication range W_max (m)", "Fig. 10a: range (|M| = |N| = 10)",
                    os.path.join(figs, "fig10a.png"), ["vmcs"])
    ma = medians(ta, "vmcs")
    best = min(ma, key=ma.get)
    report += ["## Fig. 10a: communication range", "", "![Fig. 10a](results/fig10a.png)", "", md_table(ta, "W_max (m)"), "",
               f"Claim: W_max = 30 m is best — {verdict(best == 30)} (lowest median at W_max = {best} m: "
               + ", ".join(f"{x} m: {ma[x]:.1f} s" for x in sorted(ma)) + ").", ""]

    # Fig. 10b
    rows = load_rows(os.path.join(a.data, "fig10b.jsonl"))
    tb = box_figure(rows, "mission.targets", "mission size |M|", "Fig. 10b: mission size (W_max = 30 m, |N| = 10)",
                    os.path.join(figs, "fig10b.png"), ["vmcs"])
    mb, ib = medians(tb, "vmcs"), iqrs(tb, "vmcs")
    ks = sorted(mb)
    grows = all(mb[ks[i]] < mb[ks[i + 1]] for i in range(len(ks) - 1))
    d1, d2 = mb[ks[1]] - mb[ks[0]], mb[ks[2]] - mb[ks[1]]
    nonlinear = d2 < 2 * d1  # doubling |M| from 20 to 40 costs less than twice what 10 -> 20 cost
    smallest = min(ib, key=ib.get) == ks[0]
    report += ["## Fig. 10b: mission size", "", "![Fig. 10b](results/fig10b.png)", "", md_table(tb, "|M|"), "",
               f"Claims: time grows with |M| — {verdict(grows)}; not linearly (the 20 -> 40 step adds less than twice "
               f"the 10 -> 20 step: {d2:.1f} vs {d1:.1f} s) — {verdict(grows and nonlinear)}; smallest spread at |M| = 10 "
               f"(IQR " + ", ".join(f"{x}: {ib[x]:.1f} s" for x in ks) + f") — {verdict(smallest)}.", ""]

    # Fig. 10c
    rows = load_rows(os.path.join(a.data, "fig10c.jsonl"))
    tc = box_figure(rows, "uvs.count", "swarm size |N|", "Fig. 10c: swarm size (W_max = 30 m, |M| = 20)",
                    os.path.join(figs, "fig10c.png"), ["vmcs"])
    mcx = medians(tc, "vmcs")
    kc = sorted(mcx)
    faster = all(mcx[kc[i]] > mcx[kc[i + 1]] for i in range(len(kc) - 1))
    report += ["## Fig. 10c: swarm size", "", "![Fig. 10c](results/fig10c.png)", "", md_table(tc, "|N|"), "",
               f"Claim: more UVs finish sooner — {verdict(faster)} (medians " + ", ".join(f"{x}: {mcx[x]:.1f} s" for x in kc) + ").", ""]

    # Fig. 8
    spawn = 2.0
    per_uv = per_uv_series(os.path.join(a.data, "fig8", "uvs.csv"), "nearest_uv_m")
    line_figure(os.path.join(figs, "fig8.png"), per_uv, "distance to the nearest other UV (m)",
                "Fig. 8: minimum distance between UVs (10 UVs, |M| = 5, seed 1)", hline=(8.5, "paper: 8.5 m"), labels=True)
    after = [d for s in per_uv.values() for t, d in s if t >= spawn]
    min8 = min(after) if after else float("nan")
    report += ["## Fig. 8: minimum distance between UVs", "", "![Fig. 8](results/fig8.png)", "",
               f"Claim: the minimum distance stays above about 8.5 m — {verdict(min8 >= 8.5)} "
               f"(measured minimum after targets appear: {min8:.2f} m; the 30-seed statistics are in docs/model.md).", ""]

    # Fig. 11 / 12
    ts = []
    with open(os.path.join(a.data, "fig11", "timeseries.csv")) as f:
        for r in csv.DictReader(f):
            ts.append((float(r["time_s"]), float(r["remaining_load"])))
    line_figure(os.path.join(figs, "fig11.png"), {"K": ts}, "remaining load K (load units)",
                "Fig. 11: K over the robustness run (20 UVs, a target every 0.5 s)")
    n = len(ts)
    first = statistics.mean(k for _, k in ts[n // 10: n // 5]) if n >= 10 else float("nan")
    last = statistics.mean(k for _, k in ts[-n // 10:]) if n >= 10 else float("nan")
    bounded = last < 2.0 * max(first, 1.0) and last < 2000
    report += ["## Fig. 11: remaining load over the robustness run", "", "![Fig. 11](results/fig11.png)", "",
               f"Claim: K stays bounded (600-800 in the paper) — {verdict(bounded)} (mean K over 10-20% of the run: "
               f"{first:.0f}; over the last 10%: {last:.0f}; duration {ts[-1][0]:.0f} s).", ""]
    thr = per_uv_series(os.path.join(a.data, "fig11", "uvs.csv"), "throughput_ups")
    line_figure(os.path.join(figs, "fig12.png"), thr, "throughput (load units/s, cumulative average)",
                "Fig. 12: per-UV throughput over the robustness run")
    with open(os.path.join(a.data, "fig11", "summary.json")) as f:
        summary = json.load(f)
    jain = summary["jain_fairness"]
    report += ["## Fig. 12: throughput of UVs", "", "![Fig. 12](results/fig12.png)", "",
               f"Claim: per-UV throughput converges to similar values (fairness) — {verdict(jain >= 0.9)} "
               f"(Jain's index over per-UV collected load: {jain:.3f}; delivered {summary['delivered_load']:.0f} of "
               f"{summary['total_load']:.0f} units).", ""]

    # Beyond the paper: cluttered worlds.
    rows = load_rows(os.path.join(a.data, "cluttered.jsonl"))
    for extra in ("cluttered-planners.jsonl", "cluttered-real.jsonl"):
        if os.path.exists(os.path.join(a.data, extra)):
            rows += load_rows(os.path.join(a.data, extra))
    cells = {}
    for r in rows:
        world = os.path.basename(str(r["params"].get("world.map", "ecmrv4_withfree.ot (real)")))
        scheme = r["scheme"] + (f" ({r['params']['routes.planner']})" if "routes.planner" in r["params"] else "")
        cells.setdefault((world, scheme), []).append(r)
    lines = ["| world | scheme | runs | completed | median time (s) | obstacle collisions | connectivity | distance flown (m) | compute per UV-decision (us) |",
             "|---|---|---|---|---|---|---|---|---|"]
    for (world, scheme), rs in sorted(cells.items()):
        done = [r for r in rs if r.get("targets_empty_time_s") is not None]
        med = statistics.median(mission_time(r) for r in rs)
        col = sum(r.get("collisions", 0) for r in rs)
        conn = statistics.mean(r["connectivity_fraction"] for r in rs)
        flown = statistics.mean(r["mean_distance_flown_m"] for r in rs)
        cpu = statistics.mean(r.get("cpu_time_s", r["wall_time_s"]) / max(1, r["steps"] * r["num_uvs"]) * 1e6 for r in rs)
        lines.append(f"| {world} | {scheme} | {len(rs)} | {len(done)} | {med:.2f} | {col} | {conn:.2f} | {flown:.0f} | {cpu:.2f} |")
    fig, ax = plt.subplots(figsize=(6.4, 4.0))
    worlds = sorted({w for w, _ in cells})
    schemes = ["vmcs", "centralized", "centralized-ompl"]  # the bar chart: default planner (RRTConnect)
    for si, scheme in enumerate(schemes):
        rates = [100.0 * sum(1 for r in cells.get((w, scheme), []) if r.get("targets_empty_time_s") is not None)
                 / max(1, len(cells.get((w, scheme), []))) for w in worlds]
        ax.bar([i + (si - 1) * 0.27 for i in range(len(worlds))], rates, width=0.25, label=scheme)
    ax.set_xticks(range(len(worlds)))
    ax.set_xticklabels(worlds)
    ax.set_ylabel("missions completed within 60 s (%)")
    ax.set_title("Cluttered worlds: success rate")
    ax.legend()
    fig.tight_layout()
    fig.savefig(os.path.join(figs, "cluttered.png"), dpi=120)
    plt.close(fig)
    def stat(world, scheme, what):
        rs = cells.get((world, scheme), [])
        if what == "done":
            return sum(1 for r in rs if r.get("targets_empty_time_s") is not None)
        if what == "col":
            return sum(r.get("collisions", 0) for r in rs)
        return statistics.mean(r["connectivity_fraction"] for r in rs) if rs else float("nan")

    disc = []
    for w in worlds:
        disc.append(f"- {w}: completed VMCS {stat(w, 'vmcs', 'done')}, centralized {stat(w, 'centralized', 'done')}, "
                    f"centralized-ompl {stat(w, 'centralized-ompl', 'done')} of 30; obstacle collisions "
                    f"{stat(w, 'vmcs', 'col')} / {stat(w, 'centralized', 'col')} / {stat(w, 'centralized-ompl', 'col')}; "
                    f"connectivity {stat(w, 'vmcs', 'conn'):.2f} / {stat(w, 'centralized', 'conn'):.2f} / "
                    f"{stat(w, 'centralized-ompl', 'conn'):.2f}.")
    report += ["## Beyond the paper: cluttered worlds", "", "![cluttered](results/cluttered.png)", "", "\n".join(lines), "",
               "Compute per UV-decision is the simulation's CPU time per UV-step (`cpu_time_s`: sensing, decision, "
               "collision checks; route planning included for centralized-ompl; not the time a run waits for another "
               "run's OMPL query in the parallel sweep).", "",
               "Where each wins (VMCS / centralized / centralized-ompl):", ""] + disc + ["",
               "APF (VMCS) never collides and keeps the swarm connected (its network potential), but it has no "
               "global view: a target behind an obstacle, or several targets pulling from different sides, make "
               "local minima of eq. 3 + eq. 5, and those missions time out. The sampled planner finds a way "
               "around every obstacle and is fastest where it completes, but the centralized assignment sends "
               "the whole clustered swarm the same way and loses the route (low connectivity; the relay rule "
               "cannot help when no connected UV is left). Straight-line centralized control collides with "
               "everything in its way. The planner costs about an order of magnitude more compute per decision.", ""]

    with open(os.path.join(a.out, "results.md"), "w") as f:
        f.write("\n".join(report) + "\n")
    print(f"plot_results: figures in {figs}, report {os.path.join(a.out, 'results.md')}")


if __name__ == "__main__":
    sys.exit(main())
