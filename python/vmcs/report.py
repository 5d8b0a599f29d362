"""Figures and verdicts for the paper's evaluation from the outputs of reproduce.sh.

``python3 -m vmcs.report --data DATA --out OUT`` (scripts/plot_results.py is the same
command; the vmcs package must be importable: PYTHONPATH=build/python, or installed; the
compiled extension is not needed). Reads DATA/fig*.jsonl (vmcs sweep rows, read by
vmcs.results), DATA/fig8/ and DATA/fig11/ (vmcs run folders), optionally DATA/previous/
(the same layout for the previous parameter set) and DATA/cluttered*.jsonl; writes
OUT/results/*.png and OUT/results.md. The statistics are vmcs.stats, the verdict rules
vmcs.claims and vmcs.faults. Runs that did not complete within the timeout are censored
there (Kaplan-Meier, RMST, log-rank); the box plots draw them at the timeout, as the paper
counts a failure as 60 s. The command line draws with matplotlib's Agg backend; importing
the module leaves the backend alone (a notebook keeps its own).
"""
import argparse
import math
import os
import statistics

import matplotlib.pyplot as plt
import numpy as np

from . import claims as vc
from . import faults as vf
from . import stats as vs
from .claims import fmt, fmt_ci, fmt_level, fmt_p
from .results import is_safe_completion, read_rows

COLOURS = ["#4c72b0", "#dd8452", "#55a868", "#c44e52", "#8172b2", "#937860"]
SCHEME_COLOURS = {"vmcs": COLOURS[0], "centralized": COLOURS[1], "centralized-ompl": COLOURS[2]}
VERDICT = {"holds": "**holds**", "does not hold": "**does not hold**", "untestable": "**untestable**"}
VERDICT_PLAIN = {"holds": "holds", "does not hold": "does not hold", "untestable": "untestable"}
SWEEP_FIGURES = {
    "fig9": ("number of UVs |N|", "Fig. 9: VMCS vs the centralized scheme"),
    "fig10a": ("communication range W_max (m)", "Fig. 10a: communication range"),
    "fig10b": ("mission size |M|", "Fig. 10b: mission size"),
    "fig10c": ("swarm size |N|", "Fig. 10c: swarm size"),
}
DIAG_HEADERS = {"stalled_uv_steps": "stalled UV-steps", "full_not_unloading_uv_s": "full, not unloading (UV-s)",
                "topology_changes": "topology changes", "uv_contacts": "UV contacts"}


def mission_time(row):
    """The box plots' value: the completion time, or the censoring time (the timeout)."""
    return vc.survival_of(row)[0]


# --------------------------------------------------------------------------- markdown

def md_table(rows, columns):
    """A markdown table: @columns is a list of (header, function of a row)."""
    def cell(x):  # a pipe inside a cell (|N|) would split it
        return str(x).replace("|", "\\|")
    lines = ["| " + " | ".join(cell(h) for h, _ in columns) + " |", "|" + "---|" * len(columns)]
    for r in rows:
        lines.append("| " + " | ".join(cell(f(r)) for _, f in columns) + " |")
    return "\n".join(lines)


def completed_cell(r):
    return (f"{r['completed']}/{r['runs']} ({fmt_ci(100 * r['completion'], 100 * r['completion_lo'], 100 * r['completion_hi'], 0)} %)"
            if r["completion"] is not None else "0/0")


def km_median_cell(r):
    med = fmt(r["km_median"]) if r["km_median"] is not None else "not reached"
    return f"{med} [{fmt(r['km_median_lo'])}, {fmt(r['km_median_hi'])}]"


def sweep_columns(level_name, rows, short=False):
    cols = [(level_name, lambda r: fmt_level(r["level"])), ("scheme", lambda r: r["scheme"]),
            ("runs", lambda r: r["runs"]), ("completed [95 % CI]", completed_cell),
            ("KM median (s) [95 % CI]", km_median_cell),
            ("RMST (s) [95 % CI]", lambda r: fmt_ci(r["rmst"], r["rmst_lo"], r["rmst_hi"]))]
    if short:
        return cols
    cols.append(("median of completed (s)", lambda r: fmt(r["median_completed"])))
    for d, h in DIAG_HEADERS.items():
        if any(d in r for r in rows):
            cols.append((f"{h} (mean)", lambda r, d=d: fmt(r.get(d), 1)))
    return cols


DISCUSSION = {}  # claim id -> hand-written paragraph (docs/results-discussion.md), set by main()


def read_discussion(path):
    """{claim id: paragraph} from a markdown file of '## <id>' sections; {} without the file."""
    if not path or not os.path.exists(path):
        return {}
    out, cid, buf = {}, None, []
    for line in open(path):
        if line.startswith("## "):
            if cid:
                out[cid] = " ".join(x.strip() for x in buf if x.strip())
            cid, buf = line[3:].strip(), []
        elif cid:
            buf.append(line)
    if cid:
        out[cid] = " ".join(x.strip() for x in buf if x.strip())
    return out


def claim_block(c):
    """The claim line of the current parameter set, then its discussion paragraph."""
    out = [claim_line(c), ""]
    if DISCUSSION.get(c["id"]):
        out += [DISCUSSION[c["id"]], ""]
    return out


def claim_line(c):
    verdict = VERDICT[c["verdict"]]
    reason = f" ({c['reason']})" if c["reason"] else ""
    stat = f" — {c['statistic']}" if c["statistic"] else ""
    return f"Claim: {c['claim']} — {verdict}{reason}{stat}"


def verdict_cell(c):
    return VERDICT[c["verdict"]] + (f" ({c['reason']})" if c["reason"] and c["verdict"] == "untestable" else "")


# --------------------------------------------------------------------------- figures

def no_data(ax, what):
    ax.text(0.5, 0.5, f"no data ({what})", ha="center", va="center", transform=ax.transAxes, color="grey")
    ax.set_xticks([])
    ax.set_yticks([])


def km_step(ax, times, events, tau, colour, label):
    """The KM curve S(t) (fraction of missions not completed by t) on [0, tau]."""
    km = vs.kaplan_meier(times, events)
    t = np.concatenate([[0.0], km["time"], [tau]])
    s = np.concatenate([[1.0], km["survival"], [km["survival"][-1] if km["survival"].size else 1.0]])
    ax.step(t, s, where="post", color=colour, lw=1.4, label=label)
    cens = np.asarray(times)[~np.asarray(events, bool)]
    if cens.size:  # censoring marks
        ax.plot(cens, vs.km_survival_at(km, cens), "|", color=colour, ms=8)


def box_panel(ax, summary, xlabel, schemes):
    levels, tau = summary["levels"], summary["tau"]
    width = 0.8 / len(schemes)
    for si, sc in enumerate(schemes):
        data = [summary["groups"].get((lv, sc), (np.zeros(0), None))[0] for lv in levels]
        pos = [i + (si - (len(schemes) - 1) / 2) * width for i in range(len(levels))]
        keep = [(p, d) for p, d in zip(pos, data) if d.size]
        if not keep:
            continue
        bp = ax.boxplot([d for _, d in keep], positions=[p for p, _ in keep], widths=width * 0.9,
                        patch_artist=True, manage_ticks=False)
        for patch in bp["boxes"]:
            patch.set_facecolor(SCHEME_COLOURS.get(sc, COLOURS[si % len(COLOURS)]))
        ax.plot([], [], color=SCHEME_COLOURS.get(sc, COLOURS[si % len(COLOURS)]), lw=8, label=sc)
    ax.set_xticks(range(len(levels)))
    ax.set_xticklabels([fmt_level(lv) for lv in levels])
    ax.set_xlim(-0.6, len(levels) - 0.4)
    ax.set_xlabel(xlabel)
    ax.set_ylabel(f"mission time (s; not completed = {fmt(tau, 0)} s)")
    ax.axhline(tau, color="grey", ls=":", lw=1)
    ax.legend(fontsize=8)


def sweep_figure(summary, name, path):
    """Box plots of the completion times and Kaplan-Meier curves, one file per paper figure."""
    xlabel, title = SWEEP_FIGURES[name]
    if summary is None:
        fig, ax = plt.subplots(figsize=(6.4, 4.0))
        no_data(ax, f"{name}.jsonl")
        ax.set_title(title)
        fig.savefig(path, dpi=120)
        plt.close(fig)
        return
    schemes, levels, tau = summary["schemes"], summary["levels"], summary["tau"]
    if len(schemes) > 1:  # Fig. 9: a KM panel per level, both schemes in each
        fig = plt.figure(figsize=(11, 7))
        gs = fig.add_gridspec(2, len(levels))
        box_panel(fig.add_subplot(gs[0, :]), summary, xlabel, schemes)
        for i, lv in enumerate(levels):
            ax = fig.add_subplot(gs[1, i])
            for sc in schemes:
                if (lv, sc) in summary["groups"]:
                    t, e = summary["groups"][(lv, sc)]
                    km_step(ax, t, e, tau, SCHEME_COLOURS.get(sc, "k"), f"{sc} ({int(e.sum())}/{e.size})")
            ax.set_title(f"{xlabel.split()[-1]} = {fmt_level(lv)}", fontsize=9)
            ax.set_ylim(-0.02, 1.02)
            ax.set_xlabel("time (s)")
            if i == 0:
                ax.set_ylabel("missions not completed (KM)")
            else:
                ax.set_yticklabels([])
            ax.legend(fontsize=6, loc="lower left")
    else:
        fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(11, 4.2))
        box_panel(ax1, summary, xlabel, schemes)
        for i, lv in enumerate(levels):
            t, e = summary["groups"][(lv, schemes[0])]
            km_step(ax2, t, e, tau, COLOURS[i % len(COLOURS)], f"{fmt_level(lv)} ({int(e.sum())}/{e.size})")
        ax2.set_ylim(-0.02, 1.02)
        ax2.set_xlabel("time (s)")
        ax2.set_ylabel("missions not completed (Kaplan-Meier)")
        ax2.legend(title=xlabel, fontsize=8, title_fontsize=8)
    fig.suptitle(title)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def fig8_figure(data, claim, path):
    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(11, 4.2))
    mins = claim.get("minima")
    if mins:
        ax1.hist(mins, bins=min(30, max(5, len(mins) // 2)), color=COLOURS[0], alpha=0.8)
        ax1.plot(mins, np.full(len(mins), -0.3), "|", color="k", ms=10)
        ax1.axvline(vc.FIG8_PAPER_M, color="grey", ls="--", lw=1, label="paper: 8.5 m")
        ax1.axvline(vc.FIG8_PAPER_M - vc.FIG8_TOLERANCE_M, color="grey", ls=":", lw=1, label="7.5 m (1 m tolerance)")
        ax1.set_xlabel("per-run minimum UV-UV distance after the targets appear (m)")
        ax1.set_ylabel("runs")
        ax1.set_title(f"{len(mins)} runs", fontsize=9)
        ax1.legend(fontsize=7)
    else:
        no_data(ax1, "fig8.jsonl")
    run = os.path.join(data, "fig8")
    per_uv = vc.read_csv_columns(os.path.join(run, "uvs.csv"), ["time_s", "uv", "nearest_uv_m"])
    if per_uv is not None and per_uv["time_s"].size:
        s = vc._read_json(os.path.join(run, "summary.json")) or {}
        for uv in np.unique(per_uv["uv"]):
            sel = (per_uv["uv"] == uv) & np.isfinite(per_uv["nearest_uv_m"])
            ax2.plot(per_uv["time_s"][sel], per_uv["nearest_uv_m"][sel], lw=0.8, label=f"UV {int(uv)}")
        ax2.axhline(vc.FIG8_PAPER_M, color="grey", ls="--", lw=1, label="paper: 8.5 m")
        ax2.set_xlabel("time (s)")
        ax2.set_ylabel("distance to the nearest other UV (m)")
        ax2.set_title(f"one run: {s.get('num_uvs', '?')} UVs, |M| = {s.get('num_targets', '?')}, seed {s.get('seed', '?')}",
                      fontsize=9)
        ax2.legend(fontsize=6, ncol=2)
    else:
        no_data(ax2, "fig8/uvs.csv")
    fig.suptitle("Fig. 8: minimum distance between UVs")
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def fig11_figure(data, path):
    fig, ax = plt.subplots(figsize=(7.5, 4.2))
    runs = vc.fig11_runs(data)
    n_uvs = None
    for i, (label, d) in enumerate(runs):
        ts = vc.read_csv_columns(os.path.join(d, "timeseries.csv"), ["time_s", "remaining_load"])
        if ts is None:
            continue
        col = COLOURS[i % len(COLOURS)]
        ax.plot(ts["time_s"], ts["remaining_load"], lw=0.7, color=col, label=f"seed {label}")
        h = vc.second_half_K(d)
        if h and h["mean_K"] is not None:
            ax.hlines(h["mean_K"], h["time_s"][0], h["time_s"][-1], colors=col, linestyles="--", lw=1)
        n_uvs = (vc._read_json(os.path.join(d, "summary.json")) or {}).get("num_uvs", n_uvs)
    if runs:
        ax.axhspan(*vc.K_LEVEL, color="grey", alpha=0.2, label="paper: 600-800")
        ax.set_xlabel("time (s)")
        ax.set_ylabel("remaining load K (load units)")
        ax.legend(fontsize=7)
    else:
        no_data(ax, "fig11/")
    ax.set_title("Fig. 11: K over the robustness run" + (f" ({n_uvs} UVs; dashed: mean over the second half)" if n_uvs else ""),
                 fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def fig12_figure(data, path):
    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(11, 4.2))
    runs = [(label, vc.throughput_cv(d)) for label, d in vc.fig11_runs(data)]
    runs = [(label, c) for label, c in runs if c is not None]
    if runs:
        label, first = runs[0]
        for uv, (t, thr) in sorted(first["per_uv"].items()):
            ax1.plot(t, thr, lw=0.8)
        ax1.set_xlabel("time (s)")
        ax1.set_ylabel("throughput (load units/s, cumulative average)")
        ax1.set_title(f"per UV, seed {label}", fontsize=9)
        for i, (label, c) in enumerate(runs):
            ax2.plot(c["time_s"], c["cv"], lw=0.8, color=COLOURS[i % len(COLOURS)], label=f"seed {label}")
        ax2.axhline(0.1, color="grey", ls="--", lw=1, label="CV = 0.1")
        ax2.set_ylim(0, min(2.0, max([0.2] + [float(np.max(c["cv"])) for _, c in runs if c["cv"].size])))
        ax2.set_xlabel("time (s)")
        ax2.set_ylabel("coefficient of variation across UVs")
        ax2.set_title("spread of throughput across UVs", fontsize=9)
        ax2.legend(fontsize=7)
    else:
        no_data(ax1, "fig11/*/uvs.csv")
        no_data(ax2, "fig11/*/uvs.csv")
    fig.suptitle("Fig. 12: throughput of UVs over the robustness run")
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


# --------------------------------------------------------------------------- report sections

def previous_block(prev_claims, ids, prev_summary=None, level_name=None):
    """The previous parameter set's short table and claim lines (nothing without previous data)."""
    if prev_claims is None:
        return []
    out = ["Previous parameter set (`previous/`):", ""]
    if prev_summary is not None:
        out += [md_table(prev_summary["rows"], sweep_columns(level_name, prev_summary["rows"], short=True)), ""]
    for i in ids:
        out += [claim_line(prev_claims[i]), ""]
    return out


def sweep_section(name, heading, ids, data, prev, claims, prev_claims, figs):
    s = vc.sweep_summary(data, name)
    sweep_figure(s, name, os.path.join(figs, f"{name}.png"))
    level_name = vc.LEVEL_NAMES[name]
    out = [f"## {heading}", "", f"![{SWEEP_FIGURES[name][1]}](results/{name}.png)", ""]
    if s is not None:
        out += [md_table(s["rows"], sweep_columns(level_name, s["rows"])), "",
                f"RMST: mean completion time with every run capped at tau = {fmt(s['tau'], 0)} s (the timeout); "
                "KM: Kaplan-Meier, runs not completed are censored at the timeout.", ""]
        comps = claims[ids[0]].get("comparisons")
        if name == "fig9" and comps:
            out += [md_table(comps, [(level_name, lambda r: fmt_level(r["level"])),
                                     ("RMST centralized - VMCS (s) [95 % CI]",
                                      lambda r: fmt_ci(r["effect"], r["effect_lo"], r["effect_hi"])),
                                     ("log-rank p", lambda r: fmt_p(r["logrank_p"])),
                                     ("verdict at this level", lambda r: r["verdict"])]), ""]
    for i in ids:
        out += claim_block(claims[i])
    out += previous_block(prev_claims, ids, vc.sweep_summary(prev, name) if prev_claims is not None else None, level_name)
    return out


def fig8_section(data, prev, claims, prev_claims, figs):
    c = claims["fig8"]
    fig8_figure(data, c, os.path.join(figs, "fig8.png"))
    out = ["## Fig. 8: minimum distance between UVs", "", "![Fig. 8](results/fig8.png)", ""]
    cols = [("runs", lambda r: r["runs"]), ("minimum (m)", lambda r: fmt(r["min"], 2)),
            ("quartiles (m)", lambda r: f"{fmt(r['q1'], 2)} / {fmt(r['median'], 2)} / {fmt(r['q3'], 2)}"),
            (">= 8.5 m [95 % CI]", lambda r: f"{r['above_8_5']}/{r['runs']} ({fmt_ci(100 * r['frac_8_5'], 100 * r['frac_8_5_lo'], 100 * r['frac_8_5_hi'], 0)} %)"),
            (">= 7.5 m [95 % CI]", lambda r: f"{r['above_7_5']}/{r['runs']} ({fmt_ci(100 * r['frac_7_5'], 100 * r['frac_7_5_lo'], 100 * r['frac_7_5_hi'], 0)} %)")]
    if c["table"]:
        out += [md_table(c["table"], cols), ""]
    out += claim_block(c)
    if prev_claims is not None:
        pc = prev_claims["fig8"]
        out += ["Previous parameter set (`previous/`):", ""]
        if pc["table"]:
            out += [md_table(pc["table"], cols), ""]
        out += [claim_line(pc), ""]
    return out


def fig11_cols(rows):
    cols = [("seed", lambda r: r["seed"]), ("simulated (s)", lambda r: fmt(r["t_end"], 0)),
            ("mean K, second half", lambda r: fmt(r["mean_K"], 0)),
            ("slope of K (units/s) [95 % CI, Newey-West]", lambda r: fmt_ci(r["slope"], r["slope_lo"], r["slope_hi"], 3)),
            ("arrival rate (units/s)", lambda r: fmt(r["arrival_rate"], 1))]
    if any(r.get("throughput_bound") is not None for r in rows):
        cols.append(("throughput bound (units/s)", lambda r: fmt(r.get("throughput_bound"), 1)))
    return cols


def fig12_cols():
    return [("seed", lambda r: r["seed"]), ("CV over 10-20 % of the run", lambda r: fmt(r["cv_early"], 3)),
            ("CV over the last 10 %", lambda r: fmt(r["cv_last"], 3)), ("Jain's index", lambda r: fmt(r["jain"], 3))]


def robustness_sections(data, prev, claims, prev_claims, figs):
    fig11_figure(data, os.path.join(figs, "fig11.png"))
    fig12_figure(data, os.path.join(figs, "fig12.png"))
    out = ["## Fig. 11: remaining load over the robustness run", "", "![Fig. 11](results/fig11.png)", ""]
    if claims["fig11-bounded"]["table"]:
        out += [md_table(claims["fig11-bounded"]["table"], fig11_cols(claims["fig11-bounded"]["table"])), ""]
    out += claim_block(claims["fig11-bounded"]) + claim_block(claims["fig11-level"])
    if prev_claims is not None:
        out += ["Previous parameter set (`previous/`):", ""]
        if prev_claims["fig11-bounded"]["table"]:
            out += [md_table(prev_claims["fig11-bounded"]["table"], fig11_cols(prev_claims["fig11-bounded"]["table"])), ""]
        out += [claim_line(prev_claims["fig11-bounded"]), "", claim_line(prev_claims["fig11-level"]), ""]
    out += ["## Fig. 12: throughput of UVs", "", "![Fig. 12](results/fig12.png)", ""]
    if claims["fig12"]["table"]:
        out += [md_table(claims["fig12"]["table"], fig12_cols()), ""]
    out += claim_block(claims["fig12"])
    if prev_claims is not None:
        out += ["Previous parameter set (`previous/`):", ""]
        if prev_claims["fig12"]["table"]:
            out += [md_table(prev_claims["fig12"]["table"], fig12_cols()), ""]
        out += [claim_line(prev_claims["fig12"]), ""]
    return out


def cluttered_section(data, figs):
    """Beyond the paper: cluttered worlds (nothing without DATA/cluttered.jsonl)."""
    rows = read_rows(os.path.join(data, "cluttered.jsonl"))
    if rows is None:
        return []
    for extra in ("cluttered-planners.jsonl", "cluttered-real.jsonl"):
        if os.path.exists(os.path.join(data, extra)):
            rows += read_rows(os.path.join(data, extra))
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
        if what == "runs":
            return len(rs)
        if what == "col":
            return sum(r.get("collisions", 0) for r in rs)
        return statistics.mean(r["connectivity_fraction"] for r in rs) if rs else float("nan")

    disc = []
    for w in worlds:
        disc.append(f"- {w}: completed VMCS {stat(w, 'vmcs', 'done')}/{stat(w, 'vmcs', 'runs')}, centralized "
                    f"{stat(w, 'centralized', 'done')}/{stat(w, 'centralized', 'runs')}, centralized-ompl "
                    f"{stat(w, 'centralized-ompl', 'done')}/{stat(w, 'centralized-ompl', 'runs')}; obstacle collisions "
                    f"{stat(w, 'vmcs', 'col')} / {stat(w, 'centralized', 'col')} / {stat(w, 'centralized-ompl', 'col')}; "
                    f"connectivity {stat(w, 'vmcs', 'conn'):.2f} / {stat(w, 'centralized', 'conn'):.2f} / "
                    f"{stat(w, 'centralized-ompl', 'conn'):.2f}.")
    return ["## Beyond the paper: cluttered worlds", "", "![cluttered](results/cluttered.png)", "", "\n".join(lines), "",
            "Compute per UV-decision is the simulation's CPU time per UV-step (`cpu_time_s`: sensing, decision, "
            "collision checks; route planning included for centralized-ompl; not the time a run waits for another "
            "run's OMPL query in the parallel sweep).", "",
            "Where each wins (VMCS / centralized / centralized-ompl):", ""] + disc + ["",
            "VMCS runs with the obstacle horizon (docs/model.md, \"Obstacle horizon\"): sensed obstacles repel "
            "within D_o = min(r + t_o V_max, D_c), 6.5 m for these UVs, 0.8 m on the real map. With the paper's "
            "D_c = 16.2 m for walls and trees too (t_o = 0) every surface in sight outweighs the mission pull "
            "and most cluttered missions time out (docs/calibration.md, \"Obstacle horizon\", 21 of 80 "
            "calibration runs). What is left for plain VMCS is local minima of eq. 3 + eq. 5 (a target behind a "
            "wall) and, on the real map, two UVs pushing each other off one target; the escape methods below "
            "address those. The sampled planner finds a way around every obstacle, but the centralized "
            "assignment sends the whole clustered swarm the same way and loses the route (low connectivity; "
            "the relay rule cannot help when no connected UV is left). Straight-line centralized control "
            "collides with everything in its way.", ""]


def corpus_section(data, figs):
    """Beyond the paper: maps as users bring them (issue 34; nothing without DATA/corpus.jsonl):
    every runnable corpus map, the shipped maps and the real map, fitted defaults only."""
    path = os.path.join(data, "corpus.jsonl")
    if not os.path.exists(path):
        return []
    cells = {}
    for r in read_rows(path):
        world = os.path.basename(str(r["params"].get("world.map", "?")))
        cells.setdefault((world, r["scheme"]), []).append(r)
    order = ["vmcs", "vmcs-geodesic-yield", "centralized-ompl"]
    worlds = sorted({w for w, _ in cells})
    lines = ["| map | scheme | runs | completed (95 % CI) | RMST over [0, 60 s] (95 % CI) | UV-obstacle collisions "
             "(runs with any) | UV-UV contacts per run (runs with any) | safe completions |",
             "|---|---|---|---|---|---|---|---|"]
    criterion = []
    for w in worlds:
        for scheme in order:
            rs = cells.get((w, scheme), [])
            if not rs:
                continue
            # The default completion rule (all load delivered): completion_time_s, else censored.
            tv = [(float(r["completion_time_s"]), True) if r.get("completed") and r.get("completion_time_s") is not None
                  else (float(r.get("sim_time_s") or 60.0), False) for r in rs]
            done = sum(e for _, e in tv)
            _, lo, hi = vs.wilson(done, len(rs))
            rm, _, rlo, rhi = vs.rmst([t for t, _ in tv], [e for _, e in tv], 60.0)
            col = sum(r.get("collisions", 0) for r in rs)
            col_runs = sum(1 for r in rs if r.get("collisions", 0) > 0)
            contacts = statistics.mean(r.get("uv_contacts", 0) for r in rs)
            contact_runs = sum(1 for r in rs if r.get("uv_contacts", 0) > 0)
            safe = sum(1 for r in rs if is_safe_completion(r))
            lines.append(f"| {w} | {scheme} | {len(rs)} | {done} ({100 * lo:.0f}-{100 * hi:.0f} %) | {rm:.1f} "
                         f"[{rlo:.1f}, {rhi:.1f}] | {col} ({col_runs}) | {contacts:.1f} ({contact_runs}) | {safe} |")
            if scheme.startswith("vmcs"):
                criterion.append((w, scheme, col, len(rs)))
    bad = [f"{w} {s}: {c} in {n} runs" for w, s, c, n in criterion if c > 0]
    fig, ax = plt.subplots(figsize=(8.4, 4.4))
    completion_bars(fig, ax, cells, worlds, order, worlds, "Maps as users bring them (fitted defaults only)",
                    os.path.join(figs, "corpus.png"), step=0.27, width=0.25, fontsize=7,
                    done=lambda r: bool(r.get("completed")))  # the default rule: all load delivered
    return ["## Beyond the paper: maps as users bring them", "", "![corpus](results/corpus.png)", "",
            "Every map of the corpus that runs (docs/worlds.md, \"The map corpus\"), the shipped maps and the "
            "real map, each with the default scenario fitted to it and nothing else set "
            "(docs/experiments/corpus.yaml, 30 seeds per map and scheme; runs unpaired). Completed: the "
            "default rule (all load delivered) within 60 s, Wilson 95 % interval. RMST: Kaplan-Meier restricted "
            "mean completion time, runs that time out censored at 60 s. A safe completion is a completed run "
            "with no collision of any kind (no UV-obstacle collision and no UV-UV contact). The single scan of "
            "the corpus is refused before it runs (free only along its rays) and is not here. The fit's V_max rule "
            "for UVs that move blind before their first scan came from this experiment's first run "
            "(docs/experiments/corpus.yaml says how); the run reported uses seeds not used then.", "",
            "\n".join(lines), "",
            "Issue 34's criterion, stated before the run (every VMCS scheme, 0 UV-obstacle collisions on every "
            "map): " + ("holds." if not bad else "does not hold: " + "; ".join(bad) + "."), ""]


def completion_bars(fig, ax, cells, groups, order, labels, title, path, step, width, fontsize=None, done=None):
    """Bars of the share of runs completed within 60 s per group (x) and scheme (one bar each,
    @p step apart): cells[(group, scheme)] are the runs; @p done says whether a run completed
    (default: all targets emptied, claims.survival_of). Saves @p fig to @p path and closes it."""
    done = done or (lambda r: vc.survival_of(r)[1])
    for si, scheme in enumerate(order):
        rates = [100.0 * sum(done(r) for r in cells.get((g, scheme), []))
                 / max(1, len(cells.get((g, scheme), []))) for g in groups]
        ax.bar([i + (si - (len(order) - 1) / 2) * step for i in range(len(groups))], rates, width=width,
               label=scheme)
    ax.set_xticks(range(len(groups)))
    ax.set_xticklabels(labels, fontsize=fontsize)
    ax.set_ylabel("missions completed within 60 s (%)")
    ax.set_title(title)
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def escape_section(data, figs):
    """Beyond the paper: escape from stalls (issue 13). Nothing without DATA/cluttered-escape.jsonl."""
    path = os.path.join(data, "cluttered-escape.jsonl")
    if not os.path.exists(path):
        return []
    rows = read_rows(path)
    for extra in ("cluttered-escape-real.jsonl", "cluttered.jsonl", "cluttered-real.jsonl"):
        if os.path.exists(os.path.join(data, extra)):
            rows += [r for r in read_rows(os.path.join(data, extra))
                     if r["scheme"] != "centralized" and "routes.planner" not in r["params"]]
    for extra in ("cluttered-escape-sensed.jsonl", "cluttered-escape-sensed-real.jsonl"):  # UVs map for themselves
        if os.path.exists(os.path.join(data, extra)):
            rows += [dict(r, scheme=r["scheme"] + " (sensed)") for r in read_rows(os.path.join(data, extra))]
    cells = {}
    for r in rows:
        world = os.path.basename(str(r["params"].get("world.map", "ecmrv4_withfree.ot (real)")))
        cells.setdefault((world, r["scheme"]), []).append(r)
    order = ["vmcs", "vmcs-commit", "vmcs-yield", "vmcs-geodesic", "vmcs-geodesic-yield", "vmcs (sensed)",
             "vmcs-geodesic (sensed)", "vmcs-geodesic-yield (sensed)", "centralized-ompl"]
    budget_us = 20.0  # issue 13: compute per UV-decision of the best variant
    worlds = sorted({w for w, _ in cells})
    lines = ["| world | scheme | runs | completed (95 % CI) | RMST over [0, 60 s] (95 % CI) | vs centralized-ompl: "
             "log-rank p | obstacle collisions | stalls per run | stalled UV-s per run | compute per UV-decision (us) |",
             "|---|---|---|---|---|---|---|---|---|---|"]
    best = []
    fig, ax = plt.subplots(figsize=(8.4, 4.4))
    for w in worlds:
        done_by = {}
        for scheme in order:
            rs = cells.get((w, scheme), [])
            if not rs:
                continue
            ref = cells.get((w, "centralized-ompl")) if scheme != "centralized-ompl" else None
            done, lo, hi, rm, rlo, rhi, lr = survival_cells(rs, ref)
            cpu = statistics.mean(r.get("cpu_time_s", r["wall_time_s"]) / max(1, r["steps"] * r["num_uvs"]) * 1e6
                                  for r in rs)
            done_by[scheme] = (done, len(rs), sum(r.get("collisions", 0) for r in rs), cpu)
            lines.append(f"| {w} | {scheme} | {len(rs)} | {done} ({100 * lo:.0f}-{100 * hi:.0f} %) | {rm:.1f} "
                         f"[{rlo:.1f}, {rhi:.1f}] | {lr} | {done_by[scheme][2]} | "
                         f"{statistics.mean(r.get('stalls', 0) for r in rs):.1f} | "
                         f"{statistics.mean(r.get('stalled_uv_s', 0.0) for r in rs):.1f} | {cpu:.2f} |")
        vm = {k: v for k, v in done_by.items() if k.startswith("vmcs") and v[2] == 0 and v[3] <= budget_us}
        if vm and "centralized-ompl" in done_by:
            top = max(vm, key=lambda k: (vm[k][0], -vm[k][3]))  # ties: the cheaper
            ref = done_by["centralized-ompl"]
            best.append(f"- {w}: best VMCS variant without collisions within {budget_us:g} us per decision: {top} "
                        f"{vm[top][0]}/{vm[top][1]} ({vm[top][3]:.1f} us), centralized-ompl {ref[0]}/{ref[1]} "
                        f"({ref[3]:.1f} us): {'holds' if vm[top][0] >= ref[0] else 'does not hold'}.")
    completion_bars(fig, ax, cells, worlds, order, worlds, "Escape methods in the cluttered worlds",
                    os.path.join(figs, "escape.png"), step=0.095, width=0.09, fontsize=8)
    return ["## Beyond the paper: escape from stalls", "", "![escape](results/escape.png)", "",
            "VMCS with an escape method (docs/model.md, \"Escape from stalls\"; docs/experiments/"
            "cluttered-escape*.yaml, 30 seeds per world) beside plain `vmcs` and `centralized-ompl` of the "
            "cluttered comparison above. Runs are unpaired (a run's seed comes from its experiment and run "
            "number, so adding a scheme to an experiment renumbers its runs and changes their seeds). RMST: Kaplan-Meier restricted mean completion time, runs that time out censored at 60 s. "
            "What a UV may know: `commit` and `yield` only what the paper's UV hears; `vmcs-geodesic` the "
            "scenario's map (a known environment), or, marked (sensed), only its own sensed map "
            "(docs/experiments/cluttered-escape-sensed*.yaml, `world.sensing_map: true`: each UV's OctoMap "
            "of its own scans, cells it has not seen counted free), with plain `vmcs` under the same sensing for "
            "the cost of mapping. Compute per UV-decision is the run's CPU time over UV-decisions: with sensed "
            "maps it includes inserting the scans.", "",
            "\n".join(lines), "",
            "Issue 13's criterion (the best VMCS variant completes at least as many missions as centralized-ompl, "
            f"with 0 obstacle collisions and at most {budget_us:g} us of compute per UV-decision):", ""] + best + [""] + trap_pictures(figs)


def open_batch_section(data, figs):
    """Beyond the paper: the open-space trap of many targets (issue 13; nothing without
    DATA/open-batch.jsonl): |M| = 20 and 40 at once, every escape against plain vmcs."""
    path = os.path.join(data, "open-batch.jsonl")
    if not os.path.exists(path):
        return []
    cells = {}
    for r in read_rows(path):
        cells.setdefault((int(r["params"]["mission.targets"]), r["scheme"]), []).append(r)
    order = ["vmcs", "vmcs-commit", "vmcs-yield", "centralized"]
    sizes = sorted({m for m, _ in cells})
    lines = ["| targets | scheme | runs | completed (95 % CI) | RMST over [0, 60 s] (95 % CI) | vs vmcs: log-rank p | "
             "collected (%) | stalls per run | stalled UV-s per run |", "|---|---|---|---|---|---|---|---|---|"]
    fig, ax = plt.subplots(figsize=(6.4, 3.6))
    for m in sizes:
        for scheme in order:
            rs = cells.get((m, scheme), [])
            if not rs:
                continue
            ref = cells.get((m, "vmcs")) if scheme != "vmcs" else None
            done, lo, hi, rm, rlo, rhi, lr = survival_cells(rs, ref)
            collected = statistics.mean(100.0 * (1.0 - r["remaining_load"] / r["total_load"]) if r["total_load"]
                                        else 0.0 for r in rs)
            lines.append(f"| {m} | {scheme} | {len(rs)} | {done} ({100 * lo:.0f}-{100 * hi:.0f} %) | {rm:.1f} "
                         f"[{rlo:.1f}, {rhi:.1f}] | {lr} | {collected:.1f} | "
                         f"{statistics.mean(r.get('stalls', 0) for r in rs):.1f} | "
                         f"{statistics.mean(r.get('stalled_uv_s', 0.0) for r in rs):.1f} |")
    completion_bars(fig, ax, cells, sizes, order, [f"|M| = {m}" for m in sizes], "Many targets at once, open space",
                    os.path.join(figs, "open-batch.png"), step=0.2, width=0.18)
    return ["### Open space, many targets at once", "", "![open batch](results/open-batch.png)", "",
            "The default mission (10 UVs, open space) with |M| = 20 and 40 targets appearing at once, until every "
            "target is empty (docs/experiments/open-batch.yaml, 30 seeds per size; collected: the share of the "
            "targets' load picked up). Here several targets pull "
            "from different sides, the trap `commit` is for; `vmcs-geodesic` is plain `vmcs` in open space "
            "(every goal in view) and is left out. Log-rank against plain `vmcs`, unpaired runs.", "",
            "\n".join(lines), ""]


def trap_pictures(figs):
    """The trap and its escape rendered by scripts/reproduce.sh (nothing when the stills are missing)."""
    if not all(os.path.exists(os.path.join(figs, f"trap-{s}.png")) for s in ("vmcs", "vmcs-yield")):
        return []
    return ["A trap and its escape: the real-map mission of seed 1 (`vmcs run maps/real-indoor.yaml --seed 1 "
            "--completion targets_empty --record`, then `vmcs render --view top`). With plain VMCS (left, "
            "the last frame) three UVs crowd round one target, about 1 m from it, and push each other (the walls "
            "beside it too) out of its 0.5 m pickup "
            "distance until the timeout; with `--scheme vmcs-yield` (right, the frame the mission "
            "completed) the UVs farther from it leave it to the nearest one once stalled.", "",
            "| vmcs | vmcs-yield |", "|---|---|",
            "| ![trap](results/trap-vmcs.png) | ![escape](results/trap-vmcs-yield.png) |", ""]


def links_section(data, figs):
    """Beyond the paper: radio links that walls block (nothing without DATA/links*.jsonl)."""
    rows = []
    for name in ("links.jsonl", "links-real.jsonl"):
        path = os.path.join(data, name)
        if os.path.exists(path):
            rows += read_rows(path)
    if not rows:
        return []
    cells = {}
    for r in rows:
        world = os.path.basename(str(r["params"].get("world.map", "ecmrv4_withfree.ot (real)")))
        cells.setdefault((world, r["scheme"], r["params"]["network.link_model"]), []).append(r)
    lines = ["| world | scheme | links | runs | completed (95 % CI) | RMST over [0, 60 s] (95 % CI) | connectivity (95 % CI) "
             "| link checks per run | disk vs line of sight: log-rank p |",
             "|---|---|---|---|---|---|---|---|---|"]
    worlds = sorted({w for w, _, _ in cells})
    schemes = sorted({s for _, s, _ in cells})
    fig, axes = plt.subplots(1, 2, figsize=(9.6, 3.8))
    for (world, scheme, model), rs in sorted(cells.items()):
        completed = sum(1 for r in rs if vc.survival_of(r)[1])
        tau = max(r.get("sim_time_s", 60.0) for r in rs) if completed < len(rs) else 60.0
        ref = cells.get((world, scheme, "disk")) if model == "line_of_sight" else None
        done, lo, hi, rm, rlo, rhi, lr = survival_cells(rs, ref, tau)
        cm, clo, chi = vs.mean_ci([r["connectivity_fraction"] for r in rs])
        checks = statistics.mean(r.get("link_checks", 0) for r in rs)
        lines.append(f"| {world} | {scheme} | {model} | {len(rs)} | {done} ({100 * lo:.0f}-{100 * hi:.0f} %) "
                     f"| {rm:.1f} [{rlo:.1f}, {rhi:.1f}] s | {cm:.3f} [{max(0.0, clo if clo is not None else cm):.3f}, "
                     f"{min(1.0, chi if chi is not None else cm):.3f}] | {checks:.0f} | {lr} |")
    for ax, what, label in ((axes[0], "done", "missions completed (%)"), (axes[1], "conn", "connectivity (mean)")):
        k = 0
        for scheme in schemes:
            for model in ("disk", "line_of_sight"):
                vals = []
                for w in worlds:
                    rs = cells.get((w, scheme, model), [])
                    if not rs:
                        vals.append(float("nan"))
                    elif what == "done":
                        vals.append(100.0 * sum(1 for r in rs if vc.survival_of(r)[1]) / len(rs))
                    else:
                        vals.append(statistics.mean(r["connectivity_fraction"] for r in rs))
                ax.bar([i + (k - 1.5) * 0.2 for i in range(len(worlds))], vals, width=0.18,
                       label=f"{scheme}, {model}")
                k += 1
        ax.set_xticks(range(len(worlds)))
        ax.set_xticklabels([w.replace(" (real)", "") for w in worlds], fontsize=8)
        ax.set_ylabel(label)
    axes[0].legend(fontsize=7)
    fig.suptitle("Radio links: unit disk vs line of sight")
    fig.tight_layout()
    fig.savefig(os.path.join(figs, "links.png"), dpi=120)
    plt.close(fig)
    return ["## Beyond the paper: radio links that walls block", "", "![links](results/links.png)", "",
            "The same missions under the paper's unit disk (`network.link_model: disk`) and under line of sight "
            "(`line_of_sight`: a link also needs a straight line crossing no wall; docs/worlds.md). Connectivity is "
            "the fraction of UV-steps with a route to the gateway over the real links. Completion counts carry "
            "Wilson intervals; RMST and the log-rank test treat runs not completed by the timeout as censored.", "",
            "\n".join(lines), ""]


def survival_cells(rs, ref, tau=60.0):
    """Completion statistics of runs @p rs against the reference runs @p ref (None: no test):
    completed, its Wilson 95 % interval (lo, hi), the KM RMST over [0, tau] with its interval
    (rm, rlo, rhi), and the log-rank p against @p ref as text ("" when untested or no run on
    either side completed)."""
    tv = [vc.survival_of(r) for r in rs]
    times, events = [t for t, _ in tv], [e for _, e in tv]
    done = sum(events)
    _, lo, hi = vs.wilson(done, len(rs))
    rm, _, rlo, rhi = vs.rmst(times, events, tau)
    lr = ""
    if ref is not None:
        other = [vc.survival_of(r) for r in ref]
        if any(events) or any(e for _, e in other):
            lr = fmt_p(vs.logrank([t for t, _ in other], [e for _, e in other], times, events)[1])
    return done, lo, hi, rm, rlo, rhi, lr


def sensed_section(data, figs):
    """Beyond the paper: the OMPL scheme planning on the station's sensed map (nothing without
    DATA/cluttered-sensed.jsonl); the truth-planned arm is DATA/cluttered.jsonl's centralized-ompl."""
    path = os.path.join(data, "cluttered-sensed.jsonl")
    if not os.path.exists(path):
        return []
    cells = {}
    for r in read_rows(path):
        world = os.path.basename(str(r["params"]["world.map"]))
        cells.setdefault((world, "sensed, unknown " + r["params"].get("routes.unknown", "free")), []).append(r)
    truth = os.path.join(data, "cluttered.jsonl")
    if os.path.exists(truth):
        for r in read_rows(truth):
            if r["scheme"] == "centralized-ompl":
                cells.setdefault((os.path.basename(str(r["params"]["world.map"])), "truth"), []).append(r)
    arms = ["truth", "sensed, unknown free", "sensed, unknown occupied"]
    worlds = sorted({w for w, _ in cells})
    lines = ["| world | routes planned on | runs | completed (95 % CI) | RMST over [0, 60 s] (95 % CI) | vs truth: log-rank p "
             "| obstacle collisions | connectivity | delivered load (mean) | stopped by own sensor (UV-s per run) "
             "| map copies per run | wall time per run (s) |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|"]
    fig, ax = plt.subplots(figsize=(6.4, 3.8))
    for w in worlds:
        for arm in arms:
            rs = cells.get((w, arm), [])
            if not rs:
                continue
            done, lo, hi, rm, rlo, rhi, lr = survival_cells(rs, cells.get((w, "truth")) if arm != "truth" else None)
            col = sum(r.get("collisions", 0) for r in rs)
            conn = statistics.mean(r["connectivity_fraction"] for r in rs)
            load = statistics.mean(r["delivered_load"] for r in rs)
            stops = statistics.mean(r.get("scheme_counters", {}).get("sensor_stop_steps", 0) * r["sim_time_s"]
                                    / max(1, r["steps"]) for r in rs)  # steps x dt
            copies = statistics.mean(r.get("scheme_counters", {}).get("map_copies", 0) for r in rs)
            wall = statistics.mean(r["wall_time_s"] for r in rs)
            sensed = arm != "truth"
            lines.append(f"| {w} | {arm} | {len(rs)} | {done} ({100 * lo:.0f}-{100 * hi:.0f} %) | {rm:.1f} [{rlo:.1f}, "
                         f"{rhi:.1f}] s | {lr} | {col} | {conn:.2f} | {load:.0f} | {f'{stops:.1f}' if sensed else ''} "
                         f"| {f'{copies:.1f}' if sensed else ''} | {wall:.2f} |")
    for k, arm in enumerate(arms):
        rates = []
        for w in worlds:
            rs = cells.get((w, arm), [])
            rates.append(100.0 * sum(1 for r in rs if vc.survival_of(r)[1]) / len(rs) if rs else float("nan"))
        ax.bar([i + (k - 1) * 0.27 for i in range(len(worlds))], rates, width=0.25, label=arm)
    ax.set_xticks(range(len(worlds)))
    ax.set_xticklabels(worlds)
    ax.set_ylabel("missions completed within 60 s (%)")
    ax.set_title("centralized-ompl: routes on the true world vs the sensed map")
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(os.path.join(figs, "sensed.png"), dpi=120)
    plt.close(fig)
    def share(w, arm):
        rs = cells.get((w, arm), [])
        return sum(1 for r in rs if vc.survival_of(r)[1]), len(rs), (
            statistics.mean(r["connectivity_fraction"] for r in rs) if rs else float("nan"))

    disc = []
    for w in worlds:
        (ds, ns, cs), (dt, nt, ct) = share(w, "sensed, unknown free"), share(w, "truth")
        if ns and nt:
            disc.append(f"- {w}: planned on the sensed map (unknown free) {ds}/{ns} completed, on the truth {dt}/{nt}; "
                        f"connectivity {cs:.2f} vs {ct:.2f}; obstacle collisions "
                        f"{sum(r.get('collisions', 0) for r in cells[(w, 'sensed, unknown free')])} against the truth.")
    disc += ["", "Planning on less than the truth does not cost this scheme missions here. Its failures are the swarm "
             "leaving radio range together (docs/model.md, \"Centralized baseline\"); UVs that stop short of unmapped "
             "obstacles and wait for a new route fall behind and keep links to the station, which we read as why "
             "connectivity is higher on the sensed map (a reading, not tested separately). With unknown space counted "
             "occupied no target that nobody has reported can be reached, and every mission stalls at the start."]
    return ["## Beyond the paper: planning on the sensed map", "", "![sensed](results/sensed.png)", "",
            "`centralized-ompl` with `routes.map: sensed` plans every route in copies of the station's sensed map "
            "(what connected UVs reported, `world.sensing_map`; docs/worlds.md), made at most once per "
            "`routes.map_update_interval_s` (1 s), instead of the true world; collisions are counted against the "
            "truth. The truth-planned rows are the `cluttered` experiment's runs (other seeds of the same "
            "missions: the comparison is unpaired). Completion counts carry Wilson intervals; RMST and the "
            "log-rank test treat runs not completed by 60 s as censored. \"Stopped by own sensor\": UV-seconds a "
            "UV held because its own last scan showed an obstacle on its next move that the station's copy "
            "lacked (it waits for the next copy and a new route). The wall time of the sensed rows includes "
            "building the sensed maps (`world.sensing_map`), which the truth rows do not do.", "",
            "\n".join(lines), ""] + disc + [""]


def faults_section(data, figs):
    """Beyond the paper: missions under faults (nothing without DATA/faults-*.jsonl)."""
    claims = vf.evaluate(data)
    if all(c["verdict"] == "untestable" and not c["table"] for c in claims):
        return []
    fig, axes = plt.subplots(2, 2, figsize=(10.0, 7.0), sharex="col")
    for col, c in enumerate(claims):
        s = c.get("summary") or vf.summary(data, c["id"])
        if s is None:
            for ax in axes[:, col]:
                no_data(ax, c["data"])
            continue
        for sc in vf.SCHEMES:
            rows = [r for r in s["rows"] if r["scheme"] == sc]
            if not rows:
                continue
            x = [r["level"] for r in rows]
            kw = {"color": SCHEME_COLOURS[sc], "marker": "o", "capsize": 3, "label": sc}
            axes[0, col].errorbar(x, [r["rmst"] for r in rows],
                                  yerr=[[r["rmst"] - (r["rmst_lo"] if r["rmst_lo"] is not None else r["rmst"]) for r in rows],
                                        [(r["rmst_hi"] if r["rmst_hi"] is not None else r["rmst"]) - r["rmst"] for r in rows]],
                                  **kw)
            axes[1, col].errorbar(x, [100 * r["delivered"] for r in rows],
                                  yerr=[[100 * (r["delivered"] - (r["delivered_lo"] if r["delivered_lo"] is not None else r["delivered"])) for r in rows],
                                        [100 * ((r["delivered_hi"] if r["delivered_hi"] is not None else r["delivered"]) - r["delivered"]) for r in rows]],
                                  **kw)
        axes[0, col].set_ylabel(f"mission time, RMST to {s['tau']:.0f} s (s)")
        axes[0, col].set_title(f"{c['id']}: {VERDICT_PLAIN.get(c['verdict'], c['verdict'])}")
        axes[1, col].set_ylabel("spawned load delivered (%)")
        axes[1, col].set_xlabel(s["label"])
        axes[0, col].legend(fontsize=8)
    fig.suptitle("Faults in open space: completion and delivered load (95 % intervals)")
    fig.tight_layout()
    fig.savefig(os.path.join(figs, "faults.png"), dpi=120)
    plt.close(fig)
    out = ["## Beyond the paper: faults", "",
           "Scheme by scheme as UVs fail and messages are lost (`docs/experiments/faults-failures.yaml`, "
           "`faults-loss.yaml`: open space, the paper's world, 20 seeds per level, the default mission run until "
           "the load is home; the fault model is docs/model.md, \"Faults\"). The cluttered worlds are left out: "
           "there the fault-free baselines mostly time out once the load must be home (forest, 20 seeds of "
           "experiment seed 401: VMCS 19, centralized 3, centralized-ompl 7 completed), so faults could not "
           "slow them down measurably; "
           "in open space centralized-ompl flies the centralized scheme's straight lines. A mission completes when every target is empty "
           "and every working UV has unloaded; the rest are censored at the timeout. The verdict rule is in "
           "`python/vmcs/faults.py`: the RMST increase from the fault-free level to the highest one must be "
           "smaller for VMCS than for the centralized scheme, with the 95 % interval of the difference below 0.", "",
           "![faults](results/faults.png)", "",
           md_table(claims, [("id", lambda c: f"`{c['id']}`"), ("claim", lambda c: c["claim"]),
                             ("verdict", verdict_cell), ("statistic", lambda c: c["statistic"] or "—")]), ""]
    for c in claims:
        if not c["table"]:
            continue
        out += [f"### {c['id']}", "", md_table(c["table"], [
            ("level", lambda r: fmt_level(r["level"])), ("scheme", lambda r: r["scheme"]),
            ("completed", lambda r: f"{r['completed']}/{r['runs']}"),
            ("RMST (s)", lambda r: fmt_ci(r["rmst"], r["rmst_lo"], r["rmst_hi"])),
            ("delivered (%)", lambda r: fmt_ci(100 * r["delivered"], None if r["delivered_lo"] is None else 100 * r["delivered_lo"],
                                               None if r["delivered_hi"] is None else 100 * r["delivered_hi"])),
            ("lost with failed UVs (%)", lambda r: fmt(100 * r["lost"], 1)),
            ("failed UVs", lambda r: fmt(r["failed_uvs"], 1)),
            ("UV contacts", lambda r: str(r["uv_contacts"])),
            ("closest UVs (m)", lambda r: fmt(r["min_uv_distance"], 2))]), ""]
        lo, hi = c["table"][0]["level"], c["table"][-1]["level"]
        cell = {(r["level"], r["scheme"]): r for r in c["table"]}
        said = []
        for sc in ("vmcs", "centralized"):
            a, b = cell.get((lo, sc)), cell.get((hi, sc))
            if a and b:
                said.append(f"{sc}: delivered {fmt(100 * a['delivered'], 0)} % -> {fmt(100 * b['delivered'], 0)} %, "
                            f"lost with failed UVs {fmt(100 * b['lost'], 0)} %, UV contacts {a['uv_contacts']} -> "
                            f"{b['uv_contacts']} (closest {fmt(a['min_uv_distance'], 2)} -> {fmt(b['min_uv_distance'], 2)} m)")
        out += [f"From {fmt_level(lo)} to {fmt_level(hi)}: " + "; ".join(said) + ".", ""]
    out += ["What the numbers show. A mission here completes when the *working* UVs have brought their load "
            "home, so a failure can end a mission sooner: the load a failed UV carried is lost, not awaited "
            "(`lost with failed UVs`), and the delivered share is the cost to read beside the time. VMCS "
            "hears a neighbour only through its broadcasts, and eq. 3's repulsion between UVs comes from them: "
            "as messages are lost the swarm keeps its pace but its UVs come closer and touch (`UV contacts`), "
            "while the centralized scheme waits for commands that do not arrive. The verdicts compare "
            "completion times only.", ""]
    return out


def summary_table(claims, prev_claims):
    cols = [("id", lambda c: f"`{c['id']}`"), ("claim", lambda c: c["claim"]), ("verdict", verdict_cell),
            ("statistic", lambda c: c["statistic"] or "—")]
    if prev_claims is not None:
        cols.append(("previous parameter set", lambda c: verdict_cell(prev_claims[c["id"]])))
    return md_table(claims, cols)


def main(argv=None, prog="python3 -m vmcs.report"):
    """The command line (module docstring): writes OUT/results.md and OUT/results/*.png.
    Returns the exit status (0)."""
    ap = argparse.ArgumentParser(prog=prog, description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--data", required=True, help="the data folder of reproduce.sh")
    ap.add_argument("--out", required=True, help="writes OUT/results.md and OUT/results/*.png")
    ap.add_argument("--wall-s", type=float, default=float("nan"), help="wall time of the whole reproduction (s)")
    ap.add_argument("--title-note", default="", help="an optional line under the title")
    ap.add_argument("--n-boot", type=int, default=2000, help="bootstrap replicates (fig10b-nonlinear)")
    ap.add_argument("--seed", type=int, default=12, help="bootstrap seed")
    ap.add_argument("--discussion", default=None,
                    help="hand-written paragraph per claim ('## <id>' sections; default OUT/results-discussion.md)")
    a = ap.parse_args(argv)
    plt.switch_backend("Agg")  # files only, whatever the display
    DISCUSSION.update(read_discussion(a.discussion or os.path.join(a.out, "results-discussion.md")))
    figs = os.path.join(a.out, "results")
    os.makedirs(figs, exist_ok=True)
    claims_list = vc.evaluate(a.data, n_boot=a.n_boot, seed=a.seed)
    claims = {c["id"]: c for c in claims_list}
    prev = os.path.join(a.data, "previous")
    prev_claims = {c["id"]: c for c in vc.evaluate(prev, n_boot=a.n_boot, seed=a.seed)} if os.path.isdir(prev) else None

    wall = f" Whole reproduction: {a.wall_s:.0f} s wall on the project machine." if math.isfinite(a.wall_s) else ""
    report = ["# Results: the paper's evaluation reproduced", ""]
    if a.title_note:
        report += [a.title_note, ""]
    report += ["Produced by `scripts/reproduce.sh` (experiment files in `docs/experiments/`, one parameter "
               "set for every figure: the defaults of docs/model.md). Mission completion time is the paper's "
               "metric (all targets empty). A mission not completed within the timeout is censored at the "
               "timeout: the statistics are Kaplan-Meier (KM) estimates, the restricted mean survival time "
               "(RMST: the mean time with every run capped at the timeout) and log-rank tests, with 95 % "
               "intervals; the box plots draw such runs at the timeout (the paper counts a failure as 60 s). "
               "Each claim gets a verdict by a fixed rule "
               "([docs/calibration.md](calibration.md); the rules are in `python/vmcs/claims.py`): **holds**, "
               "**does not hold**, or **untestable** when the data cannot decide (e.g. no run completed at "
               "some level, or the data is missing). Every number below is computed from the data." + wall, ""]
    report += ["## Summary", "", summary_table(claims_list, prev_claims), "",
               f"VMCS missions completed over Fig. 9 and 10a-c: {fmt(100 * vc.completion_rate(a.data), 1)} %"
               + (f" (previous parameter set: {fmt(100 * vc.completion_rate(prev), 1)} %)." if prev_claims is not None else "."), ""]

    report += sweep_section("fig9", "Fig. 9: VMCS vs the centralized scheme", ["fig9"], a.data, prev, claims, prev_claims, figs)
    report += sweep_section("fig10a", "Fig. 10a: communication range", ["fig10a"], a.data, prev, claims, prev_claims, figs)
    report += sweep_section("fig10b", "Fig. 10b: mission size", ["fig10b-grows", "fig10b-nonlinear", "fig10b-spread"],
                            a.data, prev, claims, prev_claims, figs)
    report += sweep_section("fig10c", "Fig. 10c: swarm size", ["fig10c"], a.data, prev, claims, prev_claims, figs)
    report += fig8_section(a.data, prev, claims, prev_claims, figs)
    report += robustness_sections(a.data, prev, claims, prev_claims, figs)
    report += cluttered_section(a.data, figs)
    report += links_section(a.data, figs)
    report += sensed_section(a.data, figs)
    report += escape_section(a.data, figs)
    report += open_batch_section(a.data, figs)
    report += faults_section(a.data, figs)
    report += corpus_section(a.data, figs)

    with open(os.path.join(a.out, "results.md"), "w") as f:
        f.write("\n".join(report) + "\n")
    print(f"{prog}: figures in {figs}, report {os.path.join(a.out, 'results.md')}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
