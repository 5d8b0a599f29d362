"""Verdicts on fault tolerance (beyond the paper, issue 17) from a reproduction data folder.

``evaluate(data_dir)`` reads ``faults-failures.jsonl`` (swept faults.uv_failure_rate_per_s)
and ``faults-loss.jsonl`` (swept faults.message_loss), written by scripts/reproduce.sh from
docs/experiments/faults-*.yaml, and returns one dict per claim, shaped like
vmcs.claims' (id, claim, verdict, reason, statistic, table, data). ``python3 -m vmcs.faults
DATA`` prints them (scripts/vmcs_faults.py is the same command; the package must be
importable: PYTHONPATH=build/python, or installed). Sweep rows are read by vmcs.results
(each run once; failed runs are no samples).

Survival data as for the paper's claims, with the experiments' completion rule: a mission
completes when every target is empty and every working UV has unloaded
(``completion_time_s``); a run that did not is censored at its simulated time. Per
(level, scheme): completion (Wilson), KM median, RMST over [0, tau] (tau = the timeout),
and the fraction of the spawned load delivered and lost (mean, t interval).

Rule (the same for both claims, fixed before the data was seen). The paper's premise is a
swarm that keeps working when individuals fail, and the centralized scheme depends on its
links. The claim "VMCS degrades less than the centralized scheme" is read as: the RMST
increase from the fault-free level to the highest level is smaller for VMCS,
    D = (RMST_vmcs(high) - RMST_vmcs(0)) - (RMST_cent(high) - RMST_cent(0)) < 0,
with a 95 % normal interval from the four RMST standard errors (independent groups).
holds: the interval lies below 0; does not hold: it does not (the point estimate and the
interval are reported either way); untestable: a group is missing. centralized-ompl is
reported beside them and enters no verdict.
"""
import math
import os

import numpy as np

from . import stats as vs
from .results import read_rows

EXPERIMENTS = {
    "faults-failures": ("faults.uv_failure_rate_per_s", "UV failure rate (1/s)"),
    "faults-loss": ("faults.message_loss", "message loss probability"),
}
CLAIMS = {
    "faults-failures": "As UVs fail, VMCS missions slow down less than those of the centralized scheme",
    "faults-loss": "As messages are lost, VMCS missions slow down less than those of the centralized scheme",
}
SCHEMES = ["vmcs", "centralized", "centralized-ompl"]


def survival(row):
    t = row.get("completion_time_s")
    if row.get("completed") and t is not None:
        return float(t), True
    return float(row.get("sim_time_s", 60.0)), False


def summary(data_dir, name, conf=0.95):
    """Per (level, scheme) statistics of one fault experiment; None without its data."""
    rows = read_rows(os.path.join(data_dir, f"{name}.jsonl"))
    if not rows:
        return None
    key = EXPERIMENTS[name][0]
    groups = {}
    for r in rows:
        groups.setdefault((float(r["params"][key]), r["scheme"]), []).append(r)
    tau = max(survival(r)[0] for r in rows)
    levels = sorted({lv for lv, _ in groups})
    table = []
    for lv in levels:
        for sc in SCHEMES:
            rs = groups.get((lv, sc))
            if not rs:
                continue
            t = np.array([survival(r)[0] for r in rs])
            e = np.array([survival(r)[1] for r in rs])
            k = int(e.sum())
            p, plo, phi = vs.wilson(k, len(rs), conf)
            med, mlo, mhi = vs.median(t, e, conf=conf)
            rm, rse, rlo, rhi = vs.rmst(t, e, tau, conf=conf)
            total = [max(r["total_load"], 1e-12) for r in rs]
            deliv = vs.mean_ci([r["delivered_load"] / tl for r, tl in zip(rs, total)], conf)
            lost = vs.mean_ci([r.get("lost_load", 0.0) / tl for r, tl in zip(rs, total)], conf)
            table.append({"level": lv, "scheme": sc, "runs": len(rs), "completed": k, "completion": p,
                          "completion_lo": plo, "completion_hi": phi, "km_median": med, "rmst": rm,
                          "rmst_se": rse, "rmst_lo": rlo, "rmst_hi": rhi, "delivered": deliv[0],
                          "delivered_lo": deliv[1], "delivered_hi": deliv[2], "lost": lost[0],
                          "failed_uvs": float(np.mean([r.get("failed_uvs", 0) for r in rs])),
                          "collisions": int(sum(r.get("collisions", 0) for r in rs)),
                          "uv_contacts": int(sum(r.get("uv_contacts", 0) for r in rs)),
                          "min_uv_distance": float(min(math.inf if r.get("min_uv_distance_m") is None else r["min_uv_distance_m"] for r in rs))})
    return {"key": key, "label": EXPERIMENTS[name][1], "tau": tau, "levels": levels, "rows": table}


def _row(s, level, scheme):
    return next((r for r in s["rows"] if r["level"] == level and r["scheme"] == scheme), None)


def _claim(data_dir, name, conf=0.95):
    s = summary(data_dir, name, conf)
    base = {"id": name, "claim": CLAIMS[name], "table": [], "data": f"{name}.jsonl"}
    if s is None:
        return {**base, "verdict": "untestable", "reason": f"no data ({name}.jsonl)", "statistic": ""}
    lo_lv, hi_lv = s["levels"][0], s["levels"][-1]
    cells = [_row(s, lv, sc) for lv in (lo_lv, hi_lv) for sc in ("vmcs", "centralized")]
    if any(c is None or c["rmst_se"] is None for c in cells):
        return {**base, "table": s["rows"], "verdict": "untestable",
                "reason": "a scheme or level is missing", "statistic": ""}
    v0, c0, v1, c1 = cells[0], cells[1], cells[2], cells[3]
    dv, dc = v1["rmst"] - v0["rmst"], c1["rmst"] - c0["rmst"]
    d = dv - dc
    se = math.sqrt(sum(c["rmst_se"] ** 2 for c in cells))
    z = 1.959963984540054
    lo, hi = d - z * se, d + z * se
    verdict = "holds" if hi < 0 else "does not hold"
    reason = "" if verdict == "holds" else (
        "VMCS slows down more than the centralized scheme" if lo > 0 else "the difference is not significant")
    stat = (f"RMST increase from {s['key']} = {lo_lv:g} to {hi_lv:g}: VMCS {dv:+.1f} s "
            f"({v0['rmst']:.1f} -> {v1['rmst']:.1f} s), centralized {dc:+.1f} s ({c0['rmst']:.1f} -> "
            f"{c1['rmst']:.1f} s); difference {d:+.1f} s [{lo:+.1f}, {hi:+.1f}]; completed VMCS "
            f"{v0['completed']}/{v0['runs']} -> {v1['completed']}/{v1['runs']}, centralized "
            f"{c0['completed']}/{c0['runs']} -> {c1['completed']}/{c1['runs']}")
    return {**base, "table": s["rows"], "verdict": verdict, "reason": reason, "statistic": stat,
            "difference": [d, lo, hi], "summary": s}


def evaluate(data_dir, conf=0.95):
    """The verdict on each fault claim (module docstring) from the data in @data_dir."""
    return [_claim(data_dir, name, conf) for name in EXPERIMENTS]


def main(argv=None, prog="python3 -m vmcs.faults"):
    """The command line: the verdict on each fault claim for a data folder. Returns 0."""
    import argparse

    ap = argparse.ArgumentParser(prog=prog, description="Print the verdicts on fault tolerance for a reproduction "
                                 "data folder (needs the vmcs package: PYTHONPATH=build/python, or installed).")
    ap.add_argument("data")
    a = ap.parse_args(argv)
    for c in evaluate(a.data):
        print(f"{c['id']:16s} {c['verdict']:14s} {c['reason']}\n    {c['statistic']}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
