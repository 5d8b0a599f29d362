"""Verdicts on the paper's claims (Sec. V) from a reproduction data folder.

``python3 -m vmcs.claims DATA`` prints them (scripts/vmcs_claims.py is the same command);
the package must be importable (PYTHONPATH=build/python, or installed), the compiled
extension is not needed.

``evaluate(data_dir)`` reads the outputs of scripts/reproduce.sh (``vmcs sweep`` JSON
lines and ``vmcs run`` folders, layout below) and returns one dict per claim:

  ``id``         fig9, fig10a, fig10b-grows, fig10b-nonlinear, fig10b-spread, fig10c,
                 fig8, fig11-bounded, fig11-level, fig12
  ``claim``      the claim in one sentence
  ``verdict``    "holds", "does not hold" or "untestable"
  ``reason``     why (always set for "does not hold" and "untestable", else "")
  ``statistic``  a markdown one-liner with the numbers behind the verdict
  ``score``      a point-estimate agreement in [0, 1] for an optimiser, by the claim's own
                 score rule below, which applies whatever the verdict (so an untestable
                 claim may score > 0, e.g. fig10c with one testable, well-ordered pair);
                 0 when the claim's data is missing
  ``table``      list of row dicts for the report (may be empty): one per (level, scheme)
                 for the sweeps (sweep_summary()), one per seed for fig11/fig12, one for fig8
  ``data``       the file or folder the claim was read from
and, where defined, extra keys: ``comparisons`` (fig9, fig10a, fig10b-grows, fig10c: the
pairwise tests), ``cox`` (trend claims), ``curvature`` (fig10b-nonlinear: c, lo, hi),
``brown_forsythe``, ``minima`` (fig8: the per-run minima), ``slope``, ``arrival_rate``
(fig11-bounded), ``median_K`` (fig11-level), ``cv_last``, ``cv_early`` (fig12).

Data folder (any file may be missing; a claim without its data is "untestable (no data)")
  fig9.jsonl, fig10a.jsonl, fig10b.jsonl, fig10c.jsonl  one run per line: scheme, seed,
      params {swept key: value}, targets_empty_time_s (null: not completed), sim_time_s
  fig8.jsonl   VMCS runs of the default mission, min_uv_distance_after_spawn_m per run
  fig11/seed-<S>/  robustness run folders (summary.json, timeseries.csv, uvs.csv);
      a fig11/ folder holding a run directly counts as one seed

Survival data. The metric is the mission completion time (all targets empty). A run that
did not complete is *censored* at its simulated time (the 60 s timeout), not set to
60 s: Kaplan-Meier (KM) estimates, the restricted mean survival time RMST (the area under
the KM curve up to tau = the timeout = the largest censoring time of the file, i.e. the
mean time with every run capped at the timeout) and log-rank tests. Significance level
0.05, 95 % intervals throughout (vmcs.stats documents every estimator). Sweep rows are
read by vmcs.results (each run once; failed runs are no samples).

Rules
  1. fig9 -- VMCS finishes sooner than the centralized scheme at every |N|. Per |N|:
     completion (Wilson CI) per scheme, KM median, RMST over [0, tau], log-rank p, effect
     RMST(centralized) - RMST(VMCS) with a normal CI from the two RMST standard errors.
     It holds at an |N| if RMST_vmcs < RMST_centralized and log-rank p < 0.05 with VMCS
     the group with more completions than expected (O - E > 0; a two-sided log-rank can
     be significant the other way when the KM curves cross); an |N| is
     untestable if neither scheme completes any run (or a scheme has no run there). The
     claim holds if it holds at every |N|; it is untestable if it holds wherever testable
     but some |N| is untestable; otherwise it does not hold (the |N|s are named).
     Score: the fraction of |N| with RMST_vmcs < RMST_centralized.
  2. fig10a -- W_max = 30 m is best: holds if the RMST at 30 m is the lowest and the
     log-rank tests 30 vs 20 and 30 vs 40 (every other range present) all give p < 0.05
     with 30 m the faster group (O - E > 0).
     Untestable if no group completes any run. Score: 1 if the RMST at 30 m is the
     lowest, else 0.
  3. fig10b-grows -- time grows with |M|; fig10c -- more UVs finish sooner (time falls
     with |N|). Consecutive levels pairwise: a pair holds if the RMST moves the claimed
     way and the log-rank p < 0.05 in that direction (O - E); a pair where neither group completes any run is
     untestable. The claim holds if every pair holds, is untestable if some pair is
     untestable and every testable pair holds, else does not hold. A Cox trend (PHReg,
     the level as a numeric covariate; coef < 0: time grows with it) is reported as
     context. Score: the fraction of consecutive pairs ordered the claimed way by RMST.
  4. fig10b-nonlinear -- the steps 10 -> 20 and 20 -> 40 are "almost similar" (not
     linear): c = (T40 - T20) - 2 (T20 - T10) with T = RMST (for other levels l0 < l1 <
     l2: c = (T2 - T1) - (l2 - l1)/(l1 - l0) (T1 - T0), 0 when linear); percentile
     bootstrap 95 % CI (each group resampled independently, seeded). Holds if the CI is
     entirely below 0. Untestable if any |M| group completed fewer than half of its runs
     (its RMST then mostly measures the timeout, which bends c below 0 by itself) or
     there are not exactly 3 levels. Score: 1 if c < 0 and every group completed at
     least half of its runs, else 0.
  5. fig10b-spread -- smallest spread at |M| = 10 (the lowest level): the IQR of the
     completion times of the completed runs per group; untestable if any group has fewer
     than 5 completions; holds if the IQR at 10 is the smallest and the Brown-Forsythe
     test over the groups gives p < 0.05. Score: 1 if the IQR at 10 is the smallest among
     the groups with >= 2 completions (0 otherwise, also when 10 has < 2).
  6. fig8 -- the minimum UV-UV distance stays above about 8.5 m: the per-run minimum
     after the targets spawn over all runs of fig8.jsonl; holds if at least 90 % of the
     runs have a minimum >= 7.5 m (8.5 m with 1 m tolerance for "about"). Reports the
     minimum, quartiles, the fractions >= 8.5 m and >= 7.5 m with Wilson CIs.
     Score: min(1, median per-run minimum / 8.5).
  7. fig11-bounded -- K stays bounded (does not grow linearly): per seed, the OLS slope
     of remaining_load on time_s over the second half of the run with a Newey-West (HAC)
     interval; over seeds the t-interval of the mean of the per-seed slopes (one seed:
     that seed's HAC interval). Arrival rate = spawned_load at the end / sim_time (mean
     over seeds). Holds if the upper 95 % bound of the slope < 1 % of the arrival rate.
     Score: 1 if the mean slope < 1 % of the arrival rate, else max(0, 1 - slope/arrival).
  8. fig11-level -- K oscillates at 600-800 (the paper's level): per seed the mean K over
     the second half; holds if the median over seeds is within [600, 800].
     Score: exp(-|ln(median / 700)|), 0 if the median is 0.
  9. fig12 -- per-UV throughput converges to similar values: at each uvs.csv sample the
     coefficient of variation (CV, ddof 0) across UVs of the cumulative throughput
     throughput_ups (samples where every UV is at 0 are undefined and skipped); per seed
     the mean CV over the last 10 % of the run and over 10-20 % of the run; holds if the
     median over seeds of the former is < 0.1 and below the median of the latter. Jain's
     index (summary.json) is reported. Untestable if no UV collected anything.
     Score: max(0, 1 - CV_last / 0.5) (0 if nothing was collected).

``completion_rate(data_dir)``: VMCS completions / VMCS runs over fig9 and fig10a-c.
``second_half_K(run_dir)``: the second half of a robustness run's K(t) and its slope.
"""
import csv
import glob
import json
import math
import os
import re

import numpy as np

from . import stats as vs
from .results import read_rows

ALPHA = 0.05
SWEEPS = {"fig9": "uvs.count", "fig10a": "network.range_m", "fig10b": "mission.targets", "fig10c": "uvs.count"}
LEVEL_NAMES = {"fig9": "|N|", "fig10a": "W_max (m)", "fig10b": "|M|", "fig10c": "|N|"}
DIAGNOSTICS = ("stalled_uv_steps", "full_not_unloading_uv_s", "topology_changes", "uv_contacts")
FIG8_PAPER_M = 8.5
FIG8_TOLERANCE_M = 1.0
FIG8_FRACTION = 0.9
K_LEVEL = (600.0, 800.0)

CLAIMS = {
    "fig9": "VMCS finishes missions sooner than the centralized scheme at every swarm size |N|.",
    "fig10a": "A communication range W_max = 30 m gives the shortest missions (of 20, 30, 40 m).",
    "fig10b-grows": "Mission time grows with the mission size |M|.",
    "fig10b-nonlinear": "Mission time does not grow linearly with |M| (the 20 -> 40 step is not twice the 10 -> 20 step).",
    "fig10b-spread": "The spread of mission times is smallest at |M| = 10.",
    "fig10c": "More UVs finish the mission sooner.",
    "fig8": "The minimum distance between UVs stays above about 8.5 m.",
    "fig11-bounded": "The remaining load K stays bounded over the robustness run (it does not grow linearly).",
    "fig11-level": "K oscillates at 600-800 load units (the paper's level).",
    "fig12": "Per-UV throughput converges to similar values (fairness).",
}


# --------------------------------------------------------------------------- formatting

def fmt(x, digits=1):
    """A number for the report; "n/a" for None/NaN."""
    if x is None or (isinstance(x, float) and not math.isfinite(x)):
        return "n/a"
    return f"{x:.{digits}f}"


def fmt_p(p):
    if p is None:
        return "n/a"
    return "< 0.0001" if p < 1e-4 else f"{p:.4f}" if p < 0.01 else f"{p:.3f}"


def fmt_level(v):
    return str(int(v)) if isinstance(v, (int, float)) and float(v).is_integer() else str(v)


def fmt_ci(est, lo, hi, digits=1):
    return f"{fmt(est, digits)} [{fmt(lo, digits)}, {fmt(hi, digits)}]"


def _result(cid, verdict, reason, statistic, score, table=None, data="", **extra):
    out = {"id": cid, "claim": CLAIMS[cid], "verdict": verdict, "reason": reason or "",
           "statistic": statistic, "score": float(min(1.0, max(0.0, score))), "table": table or [], "data": data}
    out.update(extra)
    return out


def _no_data(cid, what):
    return _result(cid, "untestable", f"no data ({what})", "", 0.0, data=what)


# --------------------------------------------------------------------------- reading

def load_jsonl(path):
    """The rows of a sweep's JSON-lines file, failed runs left out, each run once, sorted by
    (experiment, run); None when it does not exist: vmcs.results.read_rows(path)."""
    return read_rows(path)


def read_csv_columns(path, columns):
    """{column: float array} of a CSV file (empty cells NaN); None when it does not exist."""
    if not os.path.exists(path):
        return None
    out = {c: [] for c in columns}
    with open(path) as f:
        for r in csv.DictReader(f):
            for c in columns:
                v = r.get(c, "")
                out[c].append(float(v) if v not in ("", None) else math.nan)
    return {c: np.asarray(v, dtype=float) for c, v in out.items()}


def _read_json(path):
    if not os.path.exists(path):
        return None
    with open(path) as f:
        return json.load(f)


def survival_of(row):
    """(time, event) of one sweep row: the completion time, or the censoring time."""
    t = row.get("targets_empty_time_s")
    if t is not None and math.isfinite(float(t)):
        return float(t), True
    c = row.get("sim_time_s")
    return (float(c) if c is not None and math.isfinite(float(c)) else 60.0), False


def _sort_key(v):
    return (0, float(v)) if isinstance(v, (int, float)) else (1, str(v))


def sweep_summary(data_dir, name, conf=0.95):
    """Per-group statistics of one sweep (fig9, fig10a, fig10b, fig10c); None without data.

    Returns {"key", "tau", "levels", "schemes", "groups": {(level, scheme): (times, events)},
    "rows": [one row dict per (level, scheme)]}. A row has level, scheme, runs, completed,
    completion [lo, hi] (Wilson), km_median [lo, hi], rmst, rmst_se [lo, hi],
    median_completed and the mean of each diagnostic present in the rows (DIAGNOSTICS).
    """
    rows = load_jsonl(os.path.join(data_dir, f"{name}.jsonl"))
    if not rows:
        return None
    key = SWEEPS[name]
    raw = {}
    for r in rows:
        raw.setdefault((r["params"][key], r["scheme"]), []).append(r)
    surv = [survival_of(r) for r in rows]
    censored = [t for t, e in surv if not e]
    tau = max(censored) if censored else max(t for t, _ in surv)
    levels = sorted({lv for lv, _ in raw}, key=_sort_key)
    order = {"vmcs": 0, "centralized": 1}
    schemes = sorted({s for _, s in raw}, key=lambda s: (order.get(s, 2), s))
    groups, table = {}, []
    for lv in levels:
        for sc in schemes:
            rs = raw.get((lv, sc))
            if not rs:
                continue
            times = np.array([survival_of(r)[0] for r in rs])
            events = np.array([survival_of(r)[1] for r in rs])
            groups[(lv, sc)] = (times, events)
            k = int(events.sum())
            p, plo, phi = vs.wilson(k, len(rs), conf)
            med, mlo, mhi = vs.median(times, events, conf=conf)
            rm, rse, rlo, rhi = vs.rmst(times, events, tau, conf=conf)
            row = {"level": lv, "scheme": sc, "runs": len(rs), "completed": k, "completion": p,
                   "completion_lo": plo, "completion_hi": phi, "km_median": med, "km_median_lo": mlo,
                   "km_median_hi": mhi, "rmst": rm, "rmst_se": rse, "rmst_lo": rlo, "rmst_hi": rhi,
                   "median_completed": float(np.median(times[events])) if k else None}
            for d in DIAGNOSTICS:
                vals = [r[d] for r in rs if r.get(d) is not None]
                if vals:
                    row[d] = float(np.mean(vals))
            table.append(row)
    return {"key": key, "tau": float(tau), "levels": levels, "schemes": schemes, "groups": groups, "rows": table}


def _row(summary, level, scheme):
    for r in summary["rows"]:
        if r["level"] == level and r["scheme"] == scheme:
            return r
    return None


def _one_scheme(summary):
    """(rows, scheme) of one scheme of a sweep: VMCS when present, else the scheme with the
    most levels (ties: the first by name); rows of several schemes must not be mixed."""
    schemes = [r["scheme"] for r in summary["rows"]]
    sc = "vmcs" if "vmcs" in schemes else min(set(schemes), key=lambda x: (-schemes.count(x), x))
    return [r for r in summary["rows"] if r["scheme"] == sc], sc


def _logrank(summary, a, b):
    """(chi2, p, O-E of a): O-E > 0 means group a completes sooner than group b. A
    comparison counts only when p < 0.05 AND O-E has the claimed sign (the two-sided
    log-rank p alone can be significant the other way when survival curves cross)."""
    (ta, ea), (tb, eb) = summary["groups"][a], summary["groups"][b]
    chi2, p = vs.logrank(ta, ea, tb, eb)
    return chi2, p, vs.logrank_oe(ta, ea, tb, eb)


def fig11_runs(data_dir):
    """[(seed label, run folder)] of the robustness runs, by seed."""
    base = os.path.join(data_dir, "fig11")
    if os.path.exists(os.path.join(base, "timeseries.csv")):
        s = _read_json(os.path.join(base, "summary.json")) or {}
        return [(str(s.get("seed", "1")), base)]
    runs = []
    for d in glob.glob(os.path.join(base, "seed-*")):
        if os.path.isdir(d):
            label = os.path.basename(d)[len("seed-"):]
            m = re.match(r"-?\d+$", label)
            runs.append(((0, int(label)) if m else (1, label), label, d))
    return [(label, d) for _, label, d in sorted(runs)]


def _run_end(run_dir, times):
    s = _read_json(os.path.join(run_dir, "summary.json")) or {}
    t_end = s.get("sim_time_s")
    if t_end is None and times is not None and times.size:
        t_end = float(np.nanmax(times))
    return (float(t_end) if t_end is not None else None), s


def second_half_K(run_dir, maxlags=None):
    """The second half of a robustness run: K(t) and its trend; None without timeseries.csv.

    Returns {"time_s", "K"} (arrays, rows with time_s >= t_end / 2), "t_end" (summary
    sim_time_s, else the last sample), "mean_K", "slope", "slope_lo", "slope_hi" (OLS of K
    on time_s with a Newey-West interval, load units/s), "spawned_load" (at the end),
    "arrival_rate" (spawned_load / t_end, load units/s), "throughput_bound" (summary.json
    throughput_bound_ups when present, else None).
    """
    ts = read_csv_columns(os.path.join(run_dir, "timeseries.csv"), ["time_s", "remaining_load", "spawned_load"])
    if ts is None or ts["time_s"].size == 0:
        return None
    t_end, summary = _run_end(run_dir, ts["time_s"])
    sel = (ts["time_s"] >= t_end / 2.0) & np.isfinite(ts["remaining_load"]) & np.isfinite(ts["time_s"])
    t, k = ts["time_s"][sel], ts["remaining_load"][sel]
    slope, lo, hi = vs.ols_slope_hac(t, k, maxlags=maxlags)
    finite = ts["spawned_load"][np.isfinite(ts["spawned_load"])]
    spawned = float(finite[-1]) if finite.size else summary.get("total_load")
    return {"time_s": t, "K": k, "t_end": t_end, "mean_K": float(np.mean(k)) if k.size else None,
            "slope": slope, "slope_lo": lo, "slope_hi": hi, "spawned_load": spawned,
            "arrival_rate": (spawned / t_end) if spawned is not None and t_end else None,
            "throughput_bound": summary.get("throughput_bound_ups")}


def throughput_cv(run_dir):
    """CV across UVs of throughput_ups at each uvs.csv sample; None without uvs.csv.

    Returns {"time_s", "cv"} (samples where the CV is defined), "t_end", "cv_last" (mean
    over t >= 0.9 t_end), "cv_early" (mean over 0.1 t_end <= t < 0.2 t_end), "collected"
    (whether any UV collected anything), "jain" (summary.json), "per_uv" {uv: (t, thr)}.
    """
    u = read_csv_columns(os.path.join(run_dir, "uvs.csv"), ["time_s", "uv", "throughput_ups"])
    if u is None or u["time_s"].size == 0:
        return None
    t_end, summary = _run_end(run_dir, u["time_s"])
    times, cvs = [], []
    ok = np.isfinite(u["throughput_ups"])
    t_ok, thr_ok = u["time_s"][ok], u["throughput_ups"][ok]
    order = np.argsort(t_ok, kind="stable")
    t_ok, thr_ok = t_ok[order], thr_ok[order]
    starts = np.flatnonzero(np.r_[True, np.diff(t_ok) != 0])
    for tq, sample in zip(t_ok[starts], np.split(thr_ok, starts[1:])):
        cv = vs.coefficient_of_variation(sample)
        if cv is not None:
            times.append(tq)
            cvs.append(cv)
    times, cvs = np.asarray(times), np.asarray(cvs)

    def window(a, b):
        sel = (times >= a * t_end) & (times < b * t_end if b < 1 else times <= t_end)
        return float(np.mean(cvs[sel])) if np.any(sel) else None

    per_uv = {}
    for uv in np.unique(u["uv"]):
        sel = (u["uv"] == uv) & ok
        per_uv[int(uv)] = (u["time_s"][sel], u["throughput_ups"][sel])
    return {"time_s": times, "cv": cvs, "t_end": t_end, "cv_last": window(0.9, 1.0), "cv_early": window(0.1, 0.2),
            "collected": bool(np.nanmax(u["throughput_ups"]) > 0) if np.any(ok) else False,
            "jain": summary.get("jain_fairness"), "per_uv": per_uv}


def completion_rate(data_dir):
    """VMCS completions / VMCS runs over fig9 and fig10a-c (0.0 without any run)."""
    done = runs = 0
    for name in SWEEPS:
        for r in load_jsonl(os.path.join(data_dir, f"{name}.jsonl")) or []:
            if r.get("scheme") == "vmcs":
                runs += 1
                done += survival_of(r)[1]
    return done / runs if runs else 0.0


# --------------------------------------------------------------------------- claims

def _fig9(data_dir, conf):
    s = sweep_summary(data_dir, "fig9", conf)
    if s is None:
        return _no_data("fig9", "fig9.jsonl")
    z = vs._z(conf)
    holds, fails, untestable, parts, comps = [], [], [], [], []
    lower = compared = 0
    for lv in s["levels"]:
        rv, rc = _row(s, lv, "vmcs"), _row(s, lv, "centralized")
        name = fmt_level(lv)
        if rv is None or rc is None:
            untestable.append((name, "one scheme has no run"))
            continue
        compared += 1
        lower += rv["rmst"] < rc["rmst"]
        if rv["completed"] == 0 and rc["completed"] == 0:
            untestable.append((name, f"0/{rv['runs']} and 0/{rc['runs']} completed"))
            comps.append({"level": lv, "effect": 0.0, "effect_lo": None, "effect_hi": None, "logrank_p": None,
                          "verdict": "untestable"})
            parts.append(f"{name}: none completed")
            continue
        chi2, p, oe = _logrank(s, (lv, "vmcs"), (lv, "centralized"))
        eff = rc["rmst"] - rv["rmst"]
        se = math.hypot(rc["rmst_se"], rv["rmst_se"])
        ok = rv["rmst"] < rc["rmst"] and p is not None and p < ALPHA and oe is not None and oe > 0
        (holds if ok else fails).append(name)
        comps.append({"level": lv, "effect": eff, "effect_lo": eff - z * se, "effect_hi": eff + z * se,
                      "logrank_chi2": chi2, "logrank_p": p, "verdict": "holds" if ok else "does not hold"})
        parts.append(f"{name}: {fmt(rv['rmst'])} vs {fmt(rc['rmst'])} s (Δ {fmt_ci(eff, eff - z * se, eff + z * se)}, p {fmt_p(p)})")
    stat = f"RMST over [0, {fmt(s['tau'], 0)} s] VMCS vs centralized, |N| " + "; ".join(parts)
    score = lower / compared if compared else 0.0
    if fails:
        verdict, reason = "does not hold", "not shorter with p < 0.05 at |N| = " + ", ".join(fails)
    elif untestable:
        verdict = "untestable"
        reason = "; ".join(f"|N| = {n}: {why}" for n, why in untestable)
    else:
        verdict, reason = "holds", ""
    return _result("fig9", verdict, reason, stat, score, s["rows"], "fig9.jsonl", comparisons=comps)


def _fig10a(data_dir, conf):
    s = sweep_summary(data_dir, "fig10a", conf)
    if s is None:
        return _no_data("fig10a", "fig10a.jsonl")
    rows, sc = _one_scheme(s)
    best_row = [r for r in rows if float(r["level"]) == 30.0]
    rm = {r["level"]: r["rmst"] for r in rows}
    stat_rm = ", ".join(f"{fmt_level(r['level'])} m: {fmt(r['rmst'])} s" for r in rows)
    if not best_row:
        return _result("fig10a", "untestable", "no run at W_max = 30 m", "RMST " + stat_rm, 0.0, rows, "fig10a.jsonl")
    b = best_row[0]["level"]
    lowest = all(rm[b] < v for lv, v in rm.items() if lv != b)
    score = 1.0 if lowest and len(rm) > 1 else 0.0
    tests, comps = [], []
    for r in rows:
        if r["level"] == b:
            continue
        chi2, p, oe = _logrank(s, (b, sc), (r["level"], sc))
        tests.append((r["level"], p if oe is not None and oe > 0 else None))
        comps.append({"level": r["level"], "vs": b, "logrank_chi2": chi2, "logrank_p": p})
    stat = (f"RMST over [0, {fmt(s['tau'], 0)} s] " + stat_rm + "; log-rank 30 m vs "
            + ", ".join(f"{fmt_level(lv)} m p {fmt_p(p)}" for lv, p in tests))
    if all(r["completed"] == 0 for r in rows):
        return _result("fig10a", "untestable", "no run completed at any range", stat, score, rows, "fig10a.jsonl",
                       comparisons=comps)
    if not tests:
        return _result("fig10a", "untestable", "only W_max = 30 m was run", stat, score, rows, "fig10a.jsonl")
    if not lowest:
        low = min(rm, key=rm.get)
        return _result("fig10a", "does not hold", f"the lowest RMST is at {fmt_level(low)} m", stat, score, rows,
                       "fig10a.jsonl", comparisons=comps)
    weak = [fmt_level(lv) for lv, p in tests if p is None or p >= ALPHA]
    if weak:
        return _result("fig10a", "does not hold", "30 m is lowest but not significantly (p >= 0.05) vs "
                       + ", ".join(f"{w} m" for w in weak), stat, score, rows, "fig10a.jsonl", comparisons=comps)
    return _result("fig10a", "holds", "", stat, score, rows, "fig10a.jsonl", comparisons=comps)


def _trend(cid, name, data_dir, conf, grows):
    """Rule 3: consecutive levels ordered the claimed way (grows: RMST increases)."""
    s = sweep_summary(data_dir, name, conf)
    if s is None:
        return _no_data(cid, f"{name}.jsonl")
    rows, sc = _one_scheme(s)
    sym = LEVEL_NAMES[name]
    pairs, fails, untestable, comps = [], [], [], []
    right = 0
    for a, b in zip(rows, rows[1:]):
        la, lb = fmt_level(a["level"]), fmt_level(b["level"])
        ordered = b["rmst"] > a["rmst"] if grows else b["rmst"] < a["rmst"]
        right += ordered
        if a["completed"] == 0 and b["completed"] == 0:
            untestable.append(f"{sym} = {la} and {lb}: 0/{a['runs']} and 0/{b['runs']} completed")
            pairs.append(f"{la} -> {lb}: none completed")
            comps.append({"level": a["level"], "vs": b["level"], "logrank_p": None, "verdict": "untestable"})
            continue
        chi2, p, oe = _logrank(s, (a["level"], sc), (b["level"], sc))
        sooner = oe is not None and (oe > 0 if grows else oe < 0)  # the claimed group completes sooner
        ok = ordered and sooner and p is not None and p < ALPHA
        if not ok:
            fails.append(f"{la} -> {lb}")
        comps.append({"level": a["level"], "vs": b["level"], "logrank_chi2": chi2, "logrank_p": p,
                      "verdict": "holds" if ok else "does not hold"})
        pairs.append(f"{la} -> {lb}: {fmt(a['rmst'])} -> {fmt(b['rmst'])} s (p {fmt_p(p)})")
    times = np.concatenate([s["groups"][(r["level"], sc)][0] for r in rows])
    events = np.concatenate([s["groups"][(r["level"], sc)][1] for r in rows])
    cov = np.concatenate([np.full(r["runs"], float(r["level"])) for r in rows])
    coef, se, p = vs.cox_trend(times, events, cov)
    stat = (f"RMST over [0, {fmt(s['tau'], 0)} s], {sym} " + "; ".join(pairs)
            + f"; Cox trend coef {fmt(coef, 3)} per unit of {sym} (p {fmt_p(p)})")
    score = right / (len(rows) - 1) if len(rows) > 1 else 0.0
    if len(rows) < 2:
        verdict, reason = "untestable", f"a single {sym} level"
    elif fails:
        verdict = "does not hold"
        reason = ("not " + ("longer" if grows else "shorter") + " with p < 0.05 at " + ", ".join(fails))
    elif untestable:
        verdict, reason = "untestable", "; ".join(untestable)
    else:
        verdict, reason = "holds", ""
    return _result(cid, verdict, reason, stat, score, rows, f"{name}.jsonl", comparisons=comps,
                   cox={"coef": coef, "se": se, "p": p})


def _fig10b_nonlinear(data_dir, conf, n_boot, seed):
    s = sweep_summary(data_dir, "fig10b", conf)
    if s is None:
        return _no_data("fig10b-nonlinear", "fig10b.jsonl")
    rows, sc = _one_scheme(s)
    if len(rows) != 3:
        return _result("fig10b-nonlinear", "untestable", f"needs 3 |M| levels, has {len(rows)}", "", 0.0, rows,
                       "fig10b.jsonl")
    l0, l1, l2 = (float(r["level"]) for r in rows)
    ratio = (l2 - l1) / (l1 - l0)
    tau = s["tau"]

    def curvature(groups):
        t = [vs.rmst([x for x, _ in g], [e for _, e in g], tau)[0] for g in groups]
        return (t[2] - t[1]) - ratio * (t[1] - t[0])

    groups = [list(zip(*s["groups"][(r["level"], sc)])) for r in rows]
    c, lo, hi = vs.bootstrap_ci(curvature, groups, n_boot=n_boot, seed=seed, conf=conf)
    names = [fmt_level(r["level"]) for r in rows]
    # RMST of a group where most runs time out mostly measures the timeout (it saturates
    # at tau and bends c negative by itself), so each group must complete at least half.
    all_done = all(2 * r["completed"] >= r["runs"] and r["completed"] > 0 for r in rows)
    stat = (f"c = (T{names[2]} - T{names[1]}) - {fmt(ratio, 2)} (T{names[1]} - T{names[0]}) = {fmt_ci(c, lo, hi)} s "
            f"(T = RMST over [0, {fmt(tau, 0)} s]: " + ", ".join(f"{n}: {fmt(r['rmst'])}" for n, r in zip(names, rows))
            + f"; bootstrap {n_boot}, seed {seed})")
    score = 1.0 if c is not None and c < 0 and all_done else 0.0
    if not all_done:
        none = [f"|M| = {fmt_level(r['level'])}: {r['completed']}/{r['runs']} completed (needs half)"
                for r in rows if 2 * r["completed"] < r["runs"] or r["completed"] == 0]
        return _result("fig10b-nonlinear", "untestable", "; ".join(none), stat, score, rows, "fig10b.jsonl",
                       curvature=(c, lo, hi))
    if hi is not None and hi < 0:
        return _result("fig10b-nonlinear", "holds", "", stat, score, rows, "fig10b.jsonl", curvature=(c, lo, hi))
    why = "c >= 0 (linear or faster growth)" if c is not None and c >= 0 else "the CI of c reaches 0"
    return _result("fig10b-nonlinear", "does not hold", why, stat, score, rows, "fig10b.jsonl", curvature=(c, lo, hi))


def _fig10b_spread(data_dir, conf):
    s = sweep_summary(data_dir, "fig10b", conf)
    if s is None:
        return _no_data("fig10b-spread", "fig10b.jsonl")
    rows, sc = _one_scheme(s)
    done = {r["level"]: s["groups"][(r["level"], sc)][0][s["groups"][(r["level"], sc)][1]] for r in rows}
    spreads = {lv: vs.iqr(v) for lv, v in done.items()}
    first = rows[0]["level"]
    cand = {lv: q for lv, q in spreads.items() if len(done[lv]) >= 2}
    smallest = first in cand and len(cand) > 1 and all(cand[first] < q for lv, q in cand.items() if lv != first)
    score = 1.0 if smallest else 0.0
    stat_bf, p = vs.brown_forsythe([done[r["level"]] for r in rows])
    table = [dict(r, iqr_completed=spreads[r["level"]]) for r in rows]
    stat = ("IQR of completed runs " + ", ".join(f"|M| = {fmt_level(lv)}: {fmt(q) + ' s' if q is not None else 'n/a'} (n = {len(done[lv])})"
                                                 for lv, q in spreads.items())
            + f"; Brown-Forsythe p {fmt_p(p)}")
    few = [f"|M| = {fmt_level(lv)}: {len(v)} completed" for lv, v in done.items() if len(v) < 5]
    if len(rows) < 2:
        return _result("fig10b-spread", "untestable", "a single |M| level", stat, score, table, "fig10b.jsonl")
    if few:
        return _result("fig10b-spread", "untestable", "fewer than 5 completions: " + "; ".join(few), stat, score,
                       table, "fig10b.jsonl", brown_forsythe=(stat_bf, p))
    if not smallest:
        low = min(spreads, key=spreads.get)
        return _result("fig10b-spread", "does not hold", f"the smallest IQR is at |M| = {fmt_level(low)}", stat, score,
                       table, "fig10b.jsonl", brown_forsythe=(stat_bf, p))
    if p is None or p >= ALPHA:
        return _result("fig10b-spread", "does not hold", "smallest at |M| = 10 but Brown-Forsythe p >= 0.05", stat,
                       score, table, "fig10b.jsonl", brown_forsythe=(stat_bf, p))
    return _result("fig10b-spread", "holds", "", stat, score, table, "fig10b.jsonl", brown_forsythe=(stat_bf, p))


def _fig8(data_dir, conf):
    rows = load_jsonl(os.path.join(data_dir, "fig8.jsonl"))
    if rows is None:
        return _no_data("fig8", "fig8.jsonl")
    mins = np.array([r["min_uv_distance_after_spawn_m"] for r in rows if r.get("min_uv_distance_after_spawn_m") is not None])
    if mins.size == 0:
        return _result("fig8", "untestable", f"no run with a defined minimum distance (of {len(rows)})", "", 0.0,
                       data="fig8.jsonl")
    n = mins.size
    q1, med, q3 = np.percentile(mins, [25, 50, 75])
    thr = FIG8_PAPER_M - FIG8_TOLERANCE_M
    k85, k75 = int(np.sum(mins >= FIG8_PAPER_M)), int(np.sum(mins >= thr))
    p85, l85, h85 = vs.wilson(k85, n, conf)
    p75, l75, h75 = vs.wilson(k75, n, conf)
    row = {"runs": n, "min": float(mins.min()), "q1": float(q1), "median": float(med), "q3": float(q3),
           "above_8_5": k85, "frac_8_5": p85, "frac_8_5_lo": l85, "frac_8_5_hi": h85,
           "above_7_5": k75, "frac_7_5": p75, "frac_7_5_lo": l75, "frac_7_5_hi": h75}
    stat = (f"per-run minimum over {n} runs: min {fmt(mins.min(), 2)} m, quartiles {fmt(q1, 2)} / {fmt(med, 2)} / "
            f"{fmt(q3, 2)} m; >= 8.5 m: {k85}/{n} ({fmt_ci(100 * p85, 100 * l85, 100 * h85, 0)} %), "
            f">= 7.5 m: {k75}/{n} ({fmt_ci(100 * p75, 100 * l75, 100 * h75, 0)} %)")
    score = min(1.0, med / FIG8_PAPER_M)
    if p75 >= FIG8_FRACTION:
        return _result("fig8", "holds", "", stat, score, [row], "fig8.jsonl", minima=mins.tolist())
    return _result("fig8", "does not hold", f"only {fmt(100 * p75, 0)} % of the runs keep >= 7.5 m (needs 90 %)", stat,
                   score, [row], "fig8.jsonl", minima=mins.tolist())


def _fig11(data_dir, conf):
    runs = fig11_runs(data_dir)
    halves = [(label, second_half_K(d)) for label, d in runs]
    halves = [(label, h) for label, h in halves if h is not None and h["K"].size]
    if not halves:
        return _no_data("fig11-bounded", "fig11/"), _no_data("fig11-level", "fig11/")
    table = [{"seed": label, "t_end": h["t_end"], "mean_K": h["mean_K"], "slope": h["slope"], "slope_lo": h["slope_lo"],
              "slope_hi": h["slope_hi"], "arrival_rate": h["arrival_rate"], "throughput_bound": h["throughput_bound"]}
             for label, h in halves]
    slopes = [h["slope"] for _, h in halves if h["slope"] is not None]
    arrivals = [h["arrival_rate"] for _, h in halves if h["arrival_rate"] is not None]
    arrival = float(np.mean(arrivals)) if arrivals else None
    if len(slopes) >= 2:
        m, lo, hi = vs.mean_ci(slopes, conf)
        how = f"mean over {len(slopes)} seeds (t-interval)"
    elif slopes:
        h = next(hv for _, hv in halves if hv["slope"] is not None)
        m, lo, hi = h["slope"], h["slope_lo"], h["slope_hi"]
        how = "one seed (Newey-West interval)"
    else:
        m = lo = hi = None
        how = "no slope"
    limit = 0.01 * arrival if arrival else None
    stat = (f"slope of K over the second half: {fmt_ci(m, lo, hi, 3)} load units/s, {how}; 1 % of the arrival rate "
            f"{fmt(arrival, 1)} units/s = {fmt(limit, 3)}")
    if m is None or not arrival:
        b = _result("fig11-bounded", "untestable", "no arrivals or too short a run", stat, 0.0, table, "fig11/")
    else:
        score = 1.0 if m < limit else max(0.0, 1.0 - m / arrival)
        if hi is not None and hi < limit:
            b = _result("fig11-bounded", "holds", "", stat, score, table, "fig11/", slope=(m, lo, hi), arrival_rate=arrival)
        else:
            why = ("the upper bound of the slope is undefined" if hi is None else
                   f"K grows: the upper 95 % bound {fmt(hi, 3)} is not below {fmt(limit, 3)} units/s")
            b = _result("fig11-bounded", "does not hold", why, stat, score, table, "fig11/", slope=(m, lo, hi),
                        arrival_rate=arrival)
    means = [h["mean_K"] for _, h in halves]
    med = float(np.median(means))
    stat_l = (f"mean K over the second half, median over {len(means)} seed(s): {fmt(med, 0)} load units "
              f"(per seed: " + ", ".join(fmt(x, 0) for x in means) + "); paper 600-800")
    score_l = math.exp(-abs(math.log(med / 700.0))) if med > 0 else 0.0
    if K_LEVEL[0] <= med <= K_LEVEL[1]:
        lv = _result("fig11-level", "holds", "", stat_l, score_l, table, "fig11/", median_K=med)
    else:
        lv = _result("fig11-level", "does not hold", f"median {fmt(med, 0)} is outside 600-800", stat_l, score_l, table,
                     "fig11/", median_K=med)
    return b, lv


def _fig12(data_dir):
    runs = [(label, throughput_cv(d)) for label, d in fig11_runs(data_dir)]
    runs = [(label, c) for label, c in runs if c is not None]
    if not runs:
        return _no_data("fig12", "fig11/*/uvs.csv")
    table = [{"seed": label, "cv_early": c["cv_early"], "cv_last": c["cv_last"], "jain": c["jain"]} for label, c in runs]
    if not any(c["collected"] for _, c in runs):
        return _result("fig12", "untestable", "no UV collected any load", "", 0.0, table, "fig11/")
    last = [c["cv_last"] for _, c in runs if c["cv_last"] is not None]
    early = [c["cv_early"] for _, c in runs if c["cv_early"] is not None]
    jain = [c["jain"] for _, c in runs if c["jain"] is not None]
    m_last = float(np.median(last)) if last else None
    m_early = float(np.median(early)) if early else None
    stat = (f"CV of per-UV throughput across UVs, median over {len(runs)} seed(s): last 10 % of the run "
            f"{fmt(m_last, 3)}, 10-20 % {fmt(m_early, 3)}; Jain's index (collected load) median {fmt(np.median(jain), 3) if jain else 'n/a'}"
            + (f", min {fmt(min(jain), 3)}" if jain else ""))
    score = max(0.0, 1.0 - m_last / 0.5) if m_last is not None else 0.0
    if m_last is None or m_early is None:
        return _result("fig12", "untestable", "the CV is undefined over the last 10 % or over 10-20 % of the run",
                       stat, score, table, "fig11/")
    if m_last < 0.1 and m_last < m_early:
        return _result("fig12", "holds", "", stat, score, table, "fig11/", cv_last=m_last, cv_early=m_early)
    why = (f"CV over the last 10 % is {fmt(m_last, 3)} (needs < 0.1)" if m_last >= 0.1 else
           f"the CV does not fall: {fmt(m_early, 3)} -> {fmt(m_last, 3)}")
    return _result("fig12", "does not hold", why, stat, score, table, "fig11/", cv_last=m_last, cv_early=m_early)


def evaluate(data_dir, n_boot=2000, seed=12, conf=0.95):
    """The verdict on every claim (module docstring) from the data in @data_dir.

    Deterministic: the only random draws are the bootstrap's, from numpy's Generator
    seeded with @seed.
    """
    out = [_fig9(data_dir, conf), _fig10a(data_dir, conf),
           _trend("fig10b-grows", "fig10b", data_dir, conf, grows=True),
           _fig10b_nonlinear(data_dir, conf, n_boot, seed), _fig10b_spread(data_dir, conf),
           _trend("fig10c", "fig10c", data_dir, conf, grows=False), _fig8(data_dir, conf)]
    out += list(_fig11(data_dir, conf))
    out.append(_fig12(data_dir))
    return out


def main(argv=None, prog="python3 -m vmcs.claims"):
    """The command line: the verdict on each claim for a data folder, then the VMCS
    completion rate. Returns the exit status (0)."""
    import argparse

    ap = argparse.ArgumentParser(prog=prog, description="Print the verdict on each paper claim for a reproduction "
                                 "data folder (needs the vmcs package: PYTHONPATH=build/python, or installed).")
    ap.add_argument("data")
    ap.add_argument("--n-boot", type=int, default=2000)
    ap.add_argument("--seed", type=int, default=12)
    a = ap.parse_args(argv)
    for c in evaluate(a.data, a.n_boot, a.seed):
        print(f"{c['id']:18s} {c['verdict']:14s} score {c['score']:.2f}  {c['reason']}\n    {c['statistic']}")
    print(f"VMCS completion rate: {completion_rate(a.data):.3f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
