"""Calibration study: one parameter set for every paper figure, chosen by Optuna.

The paper leaves D_c, D_m, the gains, C_max, C_thresh, the pickup and station distances,
the eq. 6 cap, the start spread, D_c's relation to W_max and the strain ratio kappa to the
reader. This module searches them jointly against all of the paper's claims at once:

- each trial writes one overlay (the trial's values over docs/scenarios/default.yaml),
  runs the paper's experiments in this process through :func:`vmcs.sweep` (what `vmcs sweep`
  runs; Fig. 8, 9, 10a-c; docs/experiments/) at a reduced seed count and the robustness run
  (Fig. 11/12) shortened to --hour-s, on CALIBRATION seeds, and scores the claims with
  vmcs.claims;
- the objective (docs/calibration.md) is the sum of the claims' point-estimate scores
  (each in [0, 1]) plus twice the VMCS completion rate of the batch experiments;
- the study lives in an SQLite file, so an interrupted study resumes where it stopped
  (same --study, same command); TPE is seeded, so a fresh study repeats its proposals.

Calibration seeds and reporting seeds are disjoint by construction: the sweeps run with
experiment seed + CALIBRATION_SEED_OFFSET (every run seed derives from the experiment
seed and the run number), the robustness runs with seeds 1.. (the report uses 1001..).
`--check-disjoint DATA` verifies it against a reproduction's data folder.

What runs where. The sweeps and the round-trip probe of the robustness scenario run in this
process (vmcs.sweep, vmcs.run_mission: the package's compiled extension is needed). The
robustness runs themselves stay `vmcs run` processes of the --vmcs binary: a run still going
after RUN_WALL_LIMIT_S of wall time is stopped, and a mission running in this process cannot
be (no deadline in the binding; Python signals reach only the main thread, and the runs go
in parallel). `check-disjoint` and the beyond-the-paper studies list run seeds with
`vmcs sweep --list`, which the binding does not have.

Usage (scripts/calibrate.py is the same command with --root its project; the vmcs package
must be importable: PYTHONPATH=build/python, or installed):
  python3 -m vmcs.calibration all     [options]             # study, sensitivity, report: the whole calibration
  python3 -m vmcs.calibration study   [--trials N] [--seeds S] [--hour-s T] [--study FILE] [--work DIR]
  python3 -m vmcs.calibration sensitivity [--study FILE] ... # grid of the two most important parameters, +/- each one
  python3 -m vmcs.calibration report  [--study FILE] --out docs/   # docs/calibration.md and its figures
  python3 -m vmcs.calibration best    [--study FILE]        # the best trial's overlay as YAML
  python3 -m vmcs.calibration check-disjoint DATA [--study FILE]
--root DIR is the project's source tree (docs/experiments, docs/scenarios, docs/calibration;
default: the current folder). beyond_main() is scripts/calibrate_beyond.py (the settings the
paper does not have, on the cluttered worlds).
"""
import argparse
import collections
import copy
import glob
import json
import os
import shutil
import subprocess
import sys
import time

import yaml

from . import claims as vmcs_claims
from .results import read_rows

ROOT = os.getcwd()  # the project's source tree; main() sets it from --root

CALIBRATION_SEED_OFFSET = 7000  # added to each experiment file's seed
HOUR_SEEDS_CALIBRATION = [1, 2]  # robustness-run seeds of the study; the report uses 1001..
EXPERIMENTS = ["fig9", "fig10a", "fig10b", "fig10c", "fig8"]
STUDY_NAME = "vmcs-calibration"
SAMPLER_SEED = 20261215
RUN_WALL_LIMIT_S = 30  # a robustness run still going after this is stopped: no Fig. 11/12 data (score 0)

# The searched space: (scenario key, kind, low, high, log). D_c is searched either as an
# absolute range or as a fraction of W_max (categorical "dc_mode").
SPACE = [
    ("uvs.capacity", "float", 100.0, 2000.0, True),
    ("mission.pickup_distance_m", "float", 2.0, 12.0, False),
    ("mission.station_distance_m", "float", 2.0, 12.0, False),
    ("vmcs.mission_range_m", "float", 20.0, 100.0, False),
    ("vmcs.gain_collision", "float", 10.0, 400.0, True),
    ("vmcs.gain_mission", "float", 0.5, 4.0, True),
    ("vmcs.gain_network", "float", 5.0, 400.0, True),
    ("vmcs.load_threshold_fraction", "float", 0.5, 0.95, False),
    ("vmcs.station_exponent_cap", "float", 2.0, 8.0, False),
    ("uvs.start_radius_m", "float", 5.0, 20.0, False),
    ("vmcs.strain_ratio", "float", 0.3, 1.0, False),
]
DC_ABSOLUTE = ("vmcs.collision_range_m", 5.0, 20.0)  # <= the smallest W_max of Fig. 10a
DC_FRACTION = ("vmcs.collision_range_per_comm_range", 0.2, 1.0)

# The parameter set vmcs used before this study (docs/scenarios/previous-defaults.yaml).
PREVIOUS = {
    "uvs.capacity": 100.0, "mission.pickup_distance_m": 2.0, "mission.station_distance_m": 2.0,
    "vmcs.mission_range_m": 70.0, "vmcs.gain_collision": 40.0, "vmcs.gain_mission": 1.0,
    "vmcs.gain_network": 70.0, "vmcs.load_threshold_fraction": 0.9, "vmcs.station_exponent_cap": 5.0,
    "uvs.start_radius_m": 10.0, "vmcs.strain_ratio": 0.7, "dc_mode": "absolute", "vmcs.collision_range_m": 10.0,
}
# The hand-found starting point of the issue (capacity 1000, pickup 10 m, D_c 20 m, D_m 50 m, G_c 150).
HAND = dict(PREVIOUS, **{"uvs.capacity": 1000.0, "mission.pickup_distance_m": 10.0,
                         "vmcs.collision_range_m": 20.0, "vmcs.mission_range_m": 50.0, "vmcs.gain_collision": 150.0})


def log(msg):
    print(msg, file=sys.stderr, flush=True)


def params_to_overlay(params):
    """{dotted key: value} (plus dc_mode) -> a nested scenario overlay."""
    overlay = {}
    for key, value in params.items():
        if key == "dc_mode":
            continue
        if key == DC_FRACTION[0] and params.get("dc_mode") != "per_range":
            continue
        if key == DC_ABSOLUTE[0] and params.get("dc_mode") == "per_range":
            continue
        section, name = key.split(".", 1)
        overlay.setdefault(section, {})[name] = value
    if params.get("dc_mode") == "absolute":
        overlay.setdefault("vmcs", {})[DC_FRACTION[0].split(".", 1)[1]] = 0
    return overlay


def deep_merge(base, overlay):
    out = copy.deepcopy(base)
    for k, v in overlay.items():
        if isinstance(v, dict) and isinstance(out.get(k), dict):
            out[k] = deep_merge(out[k], v)
        else:
            out[k] = v
    return out


def read_yaml(path):
    with open(path) as f:
        return yaml.safe_load(f) or {}


def write_yaml(path, data):
    with open(path, "w") as f:
        yaml.safe_dump(data, f, sort_keys=False)


def write_calibration_experiment(name, base_path, seeds, seed_offset, work):
    """docs/experiments/NAME.yaml as the study runs it: @p base_path as its base, @p seeds
    seeds per cell, its seed moved by @p seed_offset. Returns the written file's path."""
    exp = read_yaml(os.path.join(ROOT, "docs", "experiments", f"{name}.yaml"))
    exp["base"] = base_path
    exp["seeds"] = seeds
    exp["seed"] = int(exp.get("seed", 1)) + seed_offset
    path = os.path.join(work, f"{name}.yaml")
    write_yaml(path, exp)
    return path


def _extension():
    """The vmcs package with its compiled extension (vmcs.sweep, vmcs.run_mission); raises
    ImportError, saying what is missing, without it."""
    import vmcs

    vmcs._extension()
    return vmcs


def sweep_in_process(name, experiment, out, jobs):
    """Runs @p experiment into @p out in this process (vmcs.sweep, as `vmcs sweep -q -j JOBS`
    does). Raises RuntimeError, prefixed with @p name, when the experiment is refused or a run
    failed (`vmcs sweep` exits non-zero then)."""
    vmcs = _extension()
    try:
        r = vmcs.sweep(experiment, out, threads=jobs)
    except vmcs.InputError as e:  # the scenario or experiment refused (ScenarioError is one)
        raise RuntimeError(f"{name}: {e}") from e
    if r["failed"]:
        runs = ", ".join(map(str, r["failed_runs"][:10])) + (", ..." if len(r["failed_runs"]) > 10 else "")
        raise RuntimeError(f"{name}: {r['failed']} of {r['ran']} runs failed (run {runs}); first: {r['first_error']}")
    return r


def run_paper_experiments(vmcs, overlay, work, seeds, hour_s, hour_seeds, jobs, seed_offset):
    """Runs the paper's experiments for @p overlay into @p work (the layout vmcs.claims reads):
    the sweeps and the round-trip probe in this process, the robustness runs with the @p vmcs
    binary (stopped at RUN_WALL_LIMIT_S of wall time).

    Returns the wall time in s. Raises RuntimeError when vmcs refuses the scenario."""
    start = time.time()
    os.makedirs(work, exist_ok=True)
    base = deep_merge(read_yaml(os.path.join(ROOT, "docs", "scenarios", "default.yaml")), overlay)
    base_path = os.path.join(work, "base.yaml")
    write_yaml(base_path, base)
    for name in EXPERIMENTS:
        exp_path = write_calibration_experiment(name, base_path, seeds, seed_offset, work)
        out = os.path.join(work, f"{name}.jsonl")
        if os.path.exists(out):
            os.remove(out)
        sweep_in_process(name, exp_path, out, jobs)
    hour = deep_merge(read_yaml(os.path.join(ROOT, "docs", "scenarios", "robustness-1h.yaml")), overlay)
    hour.setdefault("time", {})["timeout_s"] = hour_s
    hour_path = os.path.join(work, "robustness.yaml")
    write_yaml(hour_path, hour)
    # The round-trip bound first (a 2.1 s run reports it): a schedule the swarm cannot carry
    # piles up targets whatever the controller, so such a trial gets no Fig. 11/12 data
    # (score 0) instead of a long run that only shows the pile-up. In this process: the
    # summary `vmcs run ROBUSTNESS -d 2.1` writes.
    ext = _extension()
    try:
        probe = ext.Scenario.load(hour_path)
        probe.set("time.timeout_s", 2.1)
        bound = ext.run_mission(probe)
    except ext.InputError as e:
        raise RuntimeError(f"robustness: {e}") from e
    if bound["arrival_rate_ups"] > bound["throughput_bound_ups"]:
        log(f"  robustness run skipped: arrivals {bound['arrival_rate_ups']:.0f} > bound "
            f"{bound['throughput_bound_ups']:.0f} load units/s")
        return time.time() - start
    procs = []
    for s in hour_seeds:
        d = os.path.join(work, "fig11", f"seed-{s}")
        if os.path.exists(d):
            shutil.rmtree(d)
        os.makedirs(os.path.dirname(d), exist_ok=True)
        procs.append((s, d, subprocess.Popen([vmcs, "run", hour_path, "--seed", str(s), "-q", "-o", d],
                                             stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)))
        while len([p for _, _, p in procs if p.poll() is None]) >= jobs and time.time() - start < RUN_WALL_LIMIT_S:
            time.sleep(0.05)
    for s, d, p in procs:
        try:
            p.wait(timeout=max(1.0, RUN_WALL_LIMIT_S - (time.time() - start)))
        except subprocess.TimeoutExpired:
            p.kill()
            p.wait()
            parent, leaf = os.path.split(d)
            for x in os.listdir(parent):  # the killed run's staging folder (vmcs writes .NAME.partial-*)
                if x.startswith(f".{leaf}.partial"):
                    shutil.rmtree(os.path.join(parent, x), ignore_errors=True)
            log(f"  robustness run seed {s} stopped after {RUN_WALL_LIMIT_S} s of wall time (targets pile up)")
    return time.time() - start


def objective_of(claims, completion):
    """The study's objective (docs/calibration.md): for each claim its point-estimate score
    (in [0, 1]) plus 1 if its verdict (the tests of the report) holds; plus twice the VMCS
    completion rate of the batch experiments."""
    return sum(c["score"] + (1.0 if c["verdict"] == "holds" else 0.0) for c in claims) + 2.0 * completion


def evaluate_params(vmcs, params, work, a, seed_offset=CALIBRATION_SEED_OFFSET, hour_seeds=None):
    wall = run_paper_experiments(vmcs, params_to_overlay(params), work, a.seeds, a.hour_s,
                                 hour_seeds or HOUR_SEEDS_CALIBRATION, a.jobs, seed_offset)
    claims = vmcs_claims.evaluate(work, n_boot=500)
    completion = vmcs_claims.completion_rate(work)
    return objective_of(claims, completion), claims, completion, wall


def suggest(trial):
    params = {}
    for key, kind, lo, hi, logscale in SPACE:
        params[key] = trial.suggest_float(key, lo, hi, log=logscale)
    params["dc_mode"] = trial.suggest_categorical("dc_mode", ["absolute", "per_range"])
    if params["dc_mode"] == "absolute":
        params[DC_ABSOLUTE[0]] = trial.suggest_float(DC_ABSOLUTE[0], DC_ABSOLUTE[1], DC_ABSOLUTE[2])
    else:
        params[DC_FRACTION[0]] = trial.suggest_float(DC_FRACTION[0], DC_FRACTION[1], DC_FRACTION[2])
    return params


def open_study(path, create=True):
    import optuna
    optuna.logging.set_verbosity(optuna.logging.WARNING)
    storage = f"sqlite:///{os.path.abspath(path)}"
    sampler = optuna.samplers.TPESampler(seed=SAMPLER_SEED, n_startup_trials=12, multivariate=True)
    if create:
        return optuna.create_study(study_name=STUDY_NAME, storage=storage, direction="maximize", sampler=sampler,
                                   load_if_exists=True)
    return optuna.load_study(study_name=STUDY_NAME, storage=storage, sampler=sampler)


def record(trial_or_attrs, claims, completion, wall):
    attrs = {"claims": {c["id"]: {"score": c["score"], "verdict": c["verdict"]} for c in claims},
             "completion": completion, "wall_s": wall}
    for k, v in attrs.items():
        trial_or_attrs.set_user_attr(k, v)


def cmd_study(a):
    import optuna
    study = open_study(a.study)
    study.set_user_attr("seeds_per_trial", a.seeds)
    study.set_user_attr("hour_s", a.hour_s)
    study.set_user_attr("hour_seeds", HOUR_SEEDS_CALIBRATION)
    study.set_user_attr("seed_offset", CALIBRATION_SEED_OFFSET)
    done = len([t for t in study.trials if t.state == optuna.trial.TrialState.COMPLETE])
    if done == 0:  # the previous defaults and the hand-found set go first, as references
        study.enqueue_trial(PREVIOUS, user_attrs={"label": "previous defaults"})
        study.enqueue_trial(HAND, user_attrs={"label": "hand-found (issue 12)"})
    todo = max(0, a.trials - done)
    log(f"calibrate: study {a.study}: {done} trials done, {todo} to run ({a.seeds} seeds per experiment, "
        f"robustness run {a.hour_s:.0f} s x {len(HOUR_SEEDS_CALIBRATION)} seeds)")
    t0 = time.time()

    def objective(trial):
        params = suggest(trial)
        work = os.path.join(a.work, f"trial-{trial.number}")
        try:
            value, claims, completion, wall = evaluate_params(a.vmcs, params, work, a)
        finally:
            if not a.keep:
                shutil.rmtree(work, ignore_errors=True)
        record(trial, claims, completion, wall)
        held = sum(1 for c in claims if c["verdict"] == "holds")
        n = len([t for t in study.trials if t.state == optuna.trial.TrialState.COMPLETE]) + 1
        eta = (time.time() - t0) / max(1, n - done) * (a.trials - n)
        best = max(value, study.best_value) if n > 1 else value
        log(f"calibrate: trial {trial.number} ({n}/{a.trials}): objective {value:.3f} (best {best:.3f}), "
            f"completion {completion:.2f}, {held} claims hold, {wall:.0f} s; ETA {eta / 60:.0f} min")
        return value

    if todo:
        study.optimize(objective, n_trials=todo, catch=(RuntimeError,))
    log(f"calibrate: best trial {study.best_trial.number}: objective {study.best_value:.3f}")
    return 0


def importances(study):
    import optuna
    try:
        return optuna.importance.get_param_importances(
            study, evaluator=optuna.importance.FanovaImportanceEvaluator(seed=SAMPLER_SEED),
            params=[k for k, *_ in SPACE])
    except Exception as e:  # noqa: BLE001 - report rather than die: the report says which evaluator ran
        log(f"calibrate: fANOVA importances failed ({e}); no importances")
        return {}


def cmd_sensitivity(a):
    """Around the best trial: a 3 x 3 grid over the two most important parameters, and each
    parameter at 0.7x and 1.3x (clipped to its range). Results in sensitivity.json beside the study."""
    import numpy as np
    study = open_study(a.study, create=False)
    best = dict(study.best_trial.params)
    imp = importances(study)
    top = [k for k in imp if k in dict((s[0], s) for s in SPACE)][:2]
    space = {s[0]: s for s in SPACE}
    out_path = os.path.splitext(a.study)[0] + "-sensitivity.json"
    result = json.load(open(out_path)) if os.path.exists(out_path) else {"grid": [], "oneway": []}
    done_keys = {json.dumps(r["params"], sort_keys=True) for r in result["grid"] + result["oneway"]}

    def run(params, kind):
        key = json.dumps(params, sort_keys=True)
        if key in done_keys:
            return
        work = os.path.join(a.work, "sensitivity")
        value, claims, completion, wall = evaluate_params(a.vmcs, params, work, a)
        shutil.rmtree(work, ignore_errors=True)
        held = [c["id"] for c in claims if c["verdict"] == "holds"]
        pointwise = [c["id"] for c in claims if c["score"] >= 0.999]
        result[kind].append({"params": params, "objective": value, "completion": completion, "holds": held,
                             "scores": {c["id"]: c["score"] for c in claims}, "agree": pointwise, "wall_s": wall})
        done_keys.add(key)
        with open(out_path + ".partial", "w") as f:
            json.dump(result, f, indent=1)
        os.replace(out_path + ".partial", out_path)
        log(f"calibrate: sensitivity {kind} {len(result[kind])}: objective {value:.3f}, {wall:.0f} s")

    result["top"] = top
    result["best"] = best
    for k, v in best.items():
        if k not in space:
            continue
        _, _, lo, hi, _ = space[k]
        for f in (0.7, 1.3):
            p = dict(best)
            p[k] = float(min(hi, max(lo, v * f)))
            run(p, "oneway")
    if len(top) == 2:
        grids = []
        for k in top:
            _, _, lo, hi, logscale = space[k]
            grids.append(list(np.geomspace(lo, hi, 3) if logscale else np.linspace(lo, hi, 3)))
        for x in grids[0]:
            for y in grids[1]:
                p = dict(best)
                p[top[0]], p[top[1]] = float(x), float(y)
                run(p, "grid")
    return 0


def cmd_best(a):
    study = open_study(a.study, create=False)
    p = dict(study.best_trial.params)
    print(f"# calibrated by scripts/calibrate.py: study {os.path.basename(a.study)}, trial {study.best_trial.number}, "
          f"objective {study.best_value:.3f}")
    yaml.safe_dump(params_to_overlay(p), sys.stdout, sort_keys=False)
    return 0


def cmd_check_disjoint(a):
    """Run seeds of the study's sweeps (recomputed from the experiment files) vs the seeds in DATA."""
    study = open_study(a.study, create=False)
    offset = study.user_attrs.get("seed_offset", CALIBRATION_SEED_OFFSET)
    seeds_per = study.user_attrs.get("seeds_per_trial", a.seeds)
    reported = set()
    for name in EXPERIMENTS:
        rows = read_rows(os.path.join(a.data, f"{name}.jsonl"), failed=True, quiet=True)  # a failed run's seed ran
        reported |= {r["seed"] for r in rows or []}
    work = os.path.join(a.work, "seeds")
    os.makedirs(work, exist_ok=True)
    calib = set()
    for name in EXPERIMENTS:
        path = write_calibration_experiment(name, os.path.join(ROOT, "docs", "scenarios", "default.yaml"), seeds_per,
                                            offset, work)
        r = subprocess.run([a.vmcs, "sweep", path, "--list"], capture_output=True, text=True)
        if r.returncode != 0:
            raise RuntimeError(r.stderr.strip())
        calib |= {json.loads(line)["seed"] for line in r.stdout.splitlines() if line.startswith("{")}
    hour_rep = set()
    d = os.path.join(a.data, "fig11")
    if os.path.isdir(d):
        hour_rep = {int(x.split("-", 1)[1]) for x in os.listdir(d) if x.startswith("seed-")}
    shared = calib & reported
    shared_hour = set(study.user_attrs.get("hour_seeds", HOUR_SEEDS_CALIBRATION)) & hour_rep
    print(f"calibration sweeps {len(calib)} run seeds, reported sweeps {len(reported)}: {len(shared)} shared; "
          f"robustness seeds shared: {len(shared_hour)}")
    return 0 if not shared and not shared_hour else 1


# --------------------------------------------------------------------------- the report
# docs/calibration.md and its figures from the Optuna study (`report`). Everything numeric
# comes from the study file and its sensitivity results; the hand-written discussion of
# mechanisms is docs/calibration/notes.md, included where it says so. matplotlib is imported
# when a figure is drawn (Agg backend, files only).

CLAIM_ORDER = ["fig8", "fig9", "fig10a", "fig10b-grows", "fig10b-nonlinear", "fig10b-spread", "fig10c",
               "fig11-bounded", "fig11-level", "fig12"]


def _pyplot():
    import matplotlib.pyplot as plt

    plt.switch_backend("Agg")
    return plt


def _complete(study):
    import optuna
    return [t for t in study.trials if t.state == optuna.trial.TrialState.COMPLETE]


def _fmt(v):
    if isinstance(v, str):
        return v
    if abs(v) >= 100:
        return f"{v:.0f}"
    if abs(v) >= 10:
        return f"{v:.1f}"
    return f"{v:.3g}"


def _params_cell(p):
    keys = [k for k, *_ in SPACE]
    cells = [_fmt(p[k]) if k in p else "" for k in keys]
    mode = p.get("dc_mode", "")
    dc = (f"{_fmt(p[DC_ABSOLUTE[0]])} m" if mode == "absolute" else
          f"{_fmt(p[DC_FRACTION[0]])} W_max" if mode == "per_range" else "")
    return cells + [dc]


def _short(key):
    return key.split(".", 1)[1]


def _history_figure(trials, path):
    plt = _pyplot()
    xs = [t.number for t in trials]
    ys = [t.value for t in trials]
    best, b = [], float("-inf")
    for y in ys:
        b = max(b, y)
        best.append(b)
    fig, ax = plt.subplots(figsize=(6.4, 3.6))
    ax.plot(xs, ys, "o", ms=3, color="#4c72b0", label="trial")
    ax.step(xs, best, where="post", color="#dd8452", label="best so far")
    ax.set_xlabel("trial")
    ax.set_ylabel("objective")
    ax.set_title("Calibration study: optimisation history")
    ax.legend()
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def _importance_figure(imp, path):
    plt = _pyplot()
    names = list(imp)[::-1]
    fig, ax = plt.subplots(figsize=(6.4, 3.6))
    ax.barh([_short(n) for n in names], [imp[n] for n in names], color="#55a868")
    ax.set_xlabel("fANOVA importance (share of the objective's variance)")
    ax.set_title("Parameter importances")
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def _grid_figure(sens, path):
    top = sens.get("top", [])
    grid = sens.get("grid", [])
    if len(top) != 2 or not grid:
        return False
    plt = _pyplot()
    xs = sorted({r["params"][top[0]] for r in grid})
    ys = sorted({r["params"][top[1]] for r in grid})
    fig, axes = plt.subplots(1, 2, figsize=(9.6, 3.8))
    for ax, what, title in ((axes[0], "objective", "objective"), (axes[1], "holds", "claims that hold")):
        z = [[float("nan")] * len(xs) for _ in ys]
        for r in grid:
            i, j = ys.index(r["params"][top[1]]), xs.index(r["params"][top[0]])
            z[i][j] = r["objective"] if what == "objective" else len(r["holds"])
        im = ax.imshow(z, origin="lower", cmap="viridis", aspect="auto")
        for i in range(len(ys)):
            for j in range(len(xs)):
                ax.text(j, i, _fmt(z[i][j]), ha="center", va="center", color="w", fontsize=9)
        ax.set_xticks(range(len(xs)))
        ax.set_xticklabels([_fmt(x) for x in xs])
        ax.set_yticks(range(len(ys)))
        ax.set_yticklabels([_fmt(y) for y in ys])
        ax.set_xlabel(_short(top[0]))
        ax.set_ylabel(_short(top[1]))
        ax.set_title(title)
        fig.colorbar(im, ax=ax)
    fig.suptitle("Sensitivity around the best set: the two most important parameters")
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return True


def write_report(a, study, importances_fn):
    """Writes A.out/calibration.md and A.out/calibration/*.png from @p study (its sensitivity
    results beside A.study); @p importances_fn(study) gives the parameter importances.
    Returns the exit status (1 without a completed trial)."""
    trials = _complete(study)
    if not trials:
        print("calibrate: the study has no completed trial", flush=True)
        return 1
    out_md = os.path.join(a.out, "calibration.md")
    fig_dir = os.path.join(a.out, "calibration")
    os.makedirs(fig_dir, exist_ok=True)
    ranked = sorted(trials, key=lambda t: t.value, reverse=True)
    best = ranked[0]
    imp = importances_fn(study)
    sens_path = os.path.splitext(a.study)[0] + "-sensitivity.json"
    sens = json.load(open(sens_path)) if os.path.exists(sens_path) else {}
    _history_figure(sorted(trials, key=lambda t: t.number), os.path.join(fig_dir, "history.png"))
    if imp:
        _importance_figure(imp, os.path.join(fig_dir, "importances.png"))
    has_grid = _grid_figure(sens, os.path.join(fig_dir, "sensitivity.png"))
    wall = sum(t.user_attrs.get("wall_s", 0.0) for t in trials)
    span = (max(t.datetime_complete for t in trials) - min(t.datetime_start for t in trials)).total_seconds()
    seeds = study.user_attrs.get("seeds_per_trial", "?")
    hour = study.user_attrs.get("hour_s", "?")
    hour_seeds = study.user_attrs.get("hour_seeds", [])
    offset = study.user_attrs.get("seed_offset", "?")

    L = ["# Calibration: one parameter set for every figure", "",
         "Generated by `scripts/calibrate.py report` from the Optuna study `docs/calibration/study.db` "
         "(do not edit by hand; the discussion is `docs/calibration/notes.md`, included below).", "",
         "## How to rerun", "",
         "```sh",
         "export PYTHONPATH=build/python    # the vmcs package (docs/python.md, \"Analysis of results\")",
         "scripts/calibrate.py study          # the study (resumes from docs/calibration/study.db)",
         "scripts/calibrate.py sensitivity    # grid and one-way changes around the best trial",
         "scripts/calibrate.py report         # this page and docs/calibration/*.png",
         "scripts/calibrate.py all            # the three above in one command",
         "scripts/calibrate.py best           # the best set as a scenario overlay (YAML)",
         "```", "",
         f"This study: {len(trials)} completed trials, {wall / 60:.0f} min of trial wall time "
         f"({span / 60:.0f} min from the first trial to the last, on the 2-core project machine, "
         "with other work running beside it). Delete the study file to start afresh; the sampler is seeded "
         f"(TPE, seed {SAMPLER_SEED}, {12} random start-up trials, multivariate), so a fresh study "
         "proposes the same trials in the same order (the results of a trial do not depend on the machine, "
         f"except that a robustness run still going after {RUN_WALL_LIMIT_S} s of wall time is stopped "
         "and scores 0 for Fig. 11/12: a run that keeps up takes 2-5 s).", "",
         "## What each trial runs", "",
         f"- The paper's experiments `docs/experiments/fig8.yaml`, `fig9.yaml`, `fig10a.yaml`, `fig10b.yaml`, "
         f"`fig10c.yaml` through `vmcs sweep`, {seeds} seeds per cell instead of 30, with the trial's values over "
         "`docs/scenarios/default.yaml` (the experiments' own settings, e.g. |M| = 10 in Fig. 9, stay).",
         f"- The robustness run `docs/scenarios/robustness-1h.yaml` ({hour:.0f} s, seeds {', '.join(map(str, hour_seeds))}) "
         "with the same values, unless the trial's round-trip bound (docs/model.md, \"Throughput bound\") is below "
         "the arrival rate: then Fig. 11 is infeasible for any controller and the trial gets no Fig. 11/12 data.",
         f"- **Calibration seeds are disjoint from the reported ones.** The sweeps run with each experiment file's "
         f"seed + {offset} (every run seed derives from the experiment seed and the run number), the robustness runs "
         "with seeds 1, 2; the report (`scripts/reproduce.sh`) uses the experiment files' own seeds and robustness "
         "seeds 1001-1005, and checks that no run seed is shared (`calibrate.py check-disjoint`, its line is at the "
         "top of docs/results.md).",
         "- One parameter set for all of them: nothing is tuned per experiment.", "",
         "## The objective", "",
         "Maximised: for each of the paper's ten claims (Fig. 8, 9, 10a, 10b grows / not linear / smallest "
         "spread, 10c, 11 bounded / level, 12) its **score** plus 1 if its **verdict holds**, plus twice the VMCS "
         "**completion rate** of the batch experiments (fig9, fig10a-c). Verdicts are the report's own tests "
         "(python/vmcs/claims.py: log-rank, Kaplan-Meier RMST, HAC trend, Wilson intervals; every rule is "
         "quoted under \"Verdict rules\" below). Scores are point-estimate versions of the same rules in [0, 1], so a trial gets "
         "credit for the right direction before a test at its seed count can be significant:", "",
         "| claim | score |", "|---|---|",
         "| Fig. 8: min UV distance about 8.5 m | min(1, median per-run minimum / 8.5 m) |",
         "| Fig. 9: VMCS beats centralized | share of \\|N\\| with RMST(VMCS) < RMST(centralized) |",
         "| Fig. 10a: W_max = 30 m best | 1 if RMST at 30 m is the lowest |",
         "| Fig. 10b: grows with \\|M\\|; Fig. 10c: falls with \\|N\\| | share of consecutive levels ordered the right way by RMST |",
         "| Fig. 10b: not linear | 1 if (T40 - T20) - 2 (T20 - T10) < 0 and every group completed at least half of its runs |",
         "| Fig. 10b: smallest spread at \\|M\\| = 10 | 1 if the IQR (completed runs) is smallest at 10 |",
         "| Fig. 11: bounded | 1 if the second-half slope of K < 1 % of the arrival rate, else 1 - slope / arrival |",
         "| Fig. 11: at 600-800 | exp(-\\|ln(median second-half K / 700)\\|) |",
         "| Fig. 12: throughput converges | max(0, 1 - CV / 0.5), CV across UVs over the last 10 % |", "",
         "The maximum is 10 × 2 + 2 = 22.", "",
         "## The searched space", "",
         "| parameter | range | scale |", "|---|---|---|"]
    for k, kind, lo, hi, logscale in SPACE:
        L.append(f"| `{k}` | {_fmt(lo)} - {_fmt(hi)} | {'log' if logscale else 'linear'} |")
    L += [f"| D_c: `dc_mode` | absolute (`{DC_ABSOLUTE[0]}` {_fmt(DC_ABSOLUTE[1])} - "
          f"{_fmt(DC_ABSOLUTE[2])} m) or per_range (`{DC_FRACTION[0]}` "
          f"{_fmt(DC_FRACTION[1])} - {_fmt(DC_FRACTION[2])} × W_max) | categorical |", "",
          "Not searched, with the reason: the station stays at the gateway (the paper's centralized baseline puts it "
          "there and both schemes must share the mission); C_thresh is searched as its fraction of C_max; V_max, τ, "
          "the world, R_k, the transfer rate, the spawn time, the timeout, W_max = 30 m and the 0.5 s interval are "
          "the paper's. The absolute D_c stops at 20 m because Fig. 10a runs W_max = 20 m and D_c ≤ D_n.", "",
          "## Best trials", "",
          "| trial | objective | claims held | completion | " + " | ".join(_short(k) for k, *_ in SPACE) + " | D_c |",
          "|" + "---|" * (5 + len(SPACE))]
    labelled = [t for t in trials if t.user_attrs.get("label")]
    shown = ranked[:8] + [t for t in labelled if t not in ranked[:8]]
    for t in shown:
        held = sum(1 for c in t.user_attrs.get("claims", {}).values() if c["verdict"] == "holds")
        label = f" ({t.user_attrs['label']})" if t.user_attrs.get("label") else ""
        L.append(f"| {t.number}{label} | {t.value:.2f} | {held} | {t.user_attrs.get('completion', 0):.2f} | "
                 + " | ".join(_params_cell(t.params)) + " |")
    L += ["", f"The defaults of vmcs are trial {best.number}'s values (rounded as docs/model.md lists them; "
          "`scripts/calibrate.py best` prints them as an overlay).", "",
          f"### Trial {best.number} claim by claim (calibration seeds)", "",
          "| claim | verdict | score |", "|---|---|---|"]
    claims = best.user_attrs.get("claims", {})
    for cid in CLAIM_ORDER:
        if cid in claims:
            L.append(f"| {cid} | {claims[cid]['verdict']} | {claims[cid]['score']:.2f} |")
    L += ["", "How often each claim held over all trials (calibration seeds), and its best score:", "",
          "| claim | trials where it held | best score |", "|---|---|---|"]
    for cid in CLAIM_ORDER:
        vals = [t.user_attrs.get("claims", {}).get(cid) for t in trials]
        vals = [v for v in vals if v]
        if vals:
            n_hold = sum(1 for v in vals if v["verdict"] == "holds")
            L.append(f"| {cid} | {n_hold} / {len(vals)} | {max(v['score'] for v in vals):.2f} |")
    L += ["", "## Optimisation history", "", "![history](calibration/history.png)", ""]
    if imp:
        L += ["## Parameter importances", "",
              "fANOVA (Optuna's `FanovaImportanceEvaluator`, seeded) over the completed trials: the share of the "
              "objective's variance each parameter explains.", "", "![importances](calibration/importances.png)", "",
              "| parameter | importance |", "|---|---|"]
        L += [f"| `{k}` | {v:.3f} |" for k, v in imp.items()]
        L += [""]
    if sens:
        L += ["## Sensitivity around the best set", ""]
        if has_grid:
            top = sens["top"]
            L += [f"A 3 × 3 grid over the two most important parameters (`{top[0]}`, `{top[1]}`) across their whole "
                  "searched range, everything else at the best trial's values; each cell is a full trial (same seeds):",
                  "", "![sensitivity](calibration/sensitivity.png)", ""]
        if sens.get("oneway"):
            L += ["Each parameter at 0.7 × and 1.3 × its best value (clipped to the searched range), the rest at the "
                  "best values:", "", "| parameter | value | objective | claims held | which |", "|---|---|---|---|---|"]
            best_p = sens.get("best", {})
            for r in sens["oneway"]:
                changed = [k for k in r["params"] if r["params"][k] != best_p.get(k)]
                k = changed[0] if changed else "(none)"
                v = _fmt(r["params"][k]) if changed else ""
                L.append(f"| `{k}` | {v} (best {_fmt(best_p.get(k, float('nan')))}) | {r['objective']:.2f} | "
                         f"{len(r['holds'])} | {', '.join(r['holds'])} |")
            L += [""]
    doc = vmcs_claims.__doc__
    rules = doc[doc.index("Survival data."):doc.index("``completion_rate")].rstrip()
    L += ["## Verdict rules (python/vmcs/claims.py)", "",
          "The same rules give the verdicts of docs/results.md; quoted from the module:", "", "```text", rules, "```", ""]
    notes = os.path.join(a.out, "calibration", "notes.md")
    if os.path.exists(notes):
        with open(notes) as f:
            L += [f.read().rstrip(), ""]
    with open(out_md + ".partial", "w") as f:
        f.write("\n".join(L) + "\n")
    os.replace(out_md + ".partial", out_md)
    print(f"calibrate: report {out_md}, figures in {fig_dir}")
    return 0


# --------------------------------------------------------------------------- the command line

def main(argv=None, root=None, prog="python3 -m vmcs.calibration"):
    """The command line (module docstring). @p root: the project's source tree when --root is
    not given (scripts/calibrate.py passes its own). Returns the exit status."""
    global ROOT
    pre = argparse.ArgumentParser(add_help=False)
    pre.add_argument("--root", default=root or os.getcwd())
    ROOT = os.path.abspath(pre.parse_known_args(argv)[0].root)
    ap = argparse.ArgumentParser(prog=prog, description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("command", choices=["all", "study", "sensitivity", "report", "best", "check-disjoint"])
    ap.add_argument("data", nargs="?", help="check-disjoint: a reproduction's data folder")
    ap.add_argument("--root", default=ROOT, help="the project's source tree: docs/experiments, docs/scenarios "
                    f"(default {ROOT})")
    ap.add_argument("--study", default=os.path.join(ROOT, "docs", "calibration", "study.db"),
                    help="Optuna SQLite study file (resumed if it exists)")
    ap.add_argument("--trials", type=int, default=120, help="total trials of the study (default 120)")
    ap.add_argument("--seeds", type=int, default=10, help="seeds per experiment cell in a trial (default 10)")
    ap.add_argument("--hour-s", type=float, default=3600.0, help="robustness run length in a trial, s (default 3600)")
    ap.add_argument("--jobs", type=int, default=os.cpu_count() or 1, help="threads (default: all cores)")
    ap.add_argument("--work", default=os.path.join("/tmp", f"vmcs-calibrate-{os.getpid()}"), help="scratch folder")
    ap.add_argument("--keep", action="store_true", help="keep each trial's data folder")
    ap.add_argument("--vmcs", default=os.path.join(ROOT, "build", "bin", "vmcs"),
                    help="the vmcs binary: the robustness runs and `vmcs sweep --list` (the sweeps run in this "
                         "process, through the vmcs package)")
    ap.add_argument("--out", default=os.path.join(ROOT, "docs"), help="report: folder of calibration.md")
    a = ap.parse_args(argv)
    if not os.access(a.vmcs, os.X_OK):
        print(f"calibrate: {a.vmcs}: not an executable (build first: scripts/setup.sh)", file=sys.stderr)
        return 2
    if a.command in ("sensitivity", "report", "best", "check-disjoint") and not os.path.exists(a.study):
        print(f"calibrate: {a.study}: no such study (run 'scripts/calibrate.py study' first)", file=sys.stderr)
        return 2
    if a.command == "check-disjoint" and not a.data:
        print("calibrate: check-disjoint needs the data folder of a reproduction", file=sys.stderr)
        return 2
    if a.command in ("all", "study", "sensitivity"):
        try:
            _extension()
        except ImportError as e:
            print(f"calibrate: {e}", file=sys.stderr)
            return 2
    os.makedirs(os.path.dirname(os.path.abspath(a.study)), exist_ok=True)
    if a.command == "study":
        return cmd_study(a)
    if a.command == "all":
        for step in (cmd_study, cmd_sensitivity):
            rc = step(a)
            if rc:
                return rc
        return write_report(a, open_study(a.study, create=False), importances)
    if a.command == "sensitivity":
        return cmd_sensitivity(a)
    if a.command == "best":
        return cmd_best(a)
    if a.command == "check-disjoint":
        return cmd_check_disjoint(a)
    return write_report(a, open_study(a.study, create=False), importances)


# --------------------------------------------------------------------------- beyond the paper
# Settings the paper does not have, calibrated on the cluttered worlds (docs/calibration.md,
# docs/calibration/notes.md): scripts/calibrate_beyond.py is beyond_main().

# study -> (swept key, column label, tie-break: larger value wins when True, label of value 0)
BEYOND_STUDIES = {
    "obstacle-horizon": ("vmcs.obstacle_horizon_s", "t_o (s)", False, " (= D_c)"),
    "geodesic-cell": ("vmcs.geodesic_cell_radii", "cell (body radii)", True, ""),
}


def run_seeds(vmcs, experiment):
    """The run seeds of @p experiment (`vmcs sweep --list` of the @p vmcs binary)."""
    out = subprocess.run([vmcs, "sweep", experiment, "--list"], check=True, capture_output=True, text=True).stdout
    return {json.loads(line)["seed"] for line in out.splitlines() if line.strip()}


def beyond_main(argv=None, root=None, prog="scripts/calibrate_beyond.py"):
    """Calibrates a setting the paper does not have on the cluttered worlds (docs/calibration.md).

    Studies (--study):
      obstacle-horizon  vmcs.obstacle_horizon_s, plain vmcs ("Obstacle horizon")
      geodesic-cell     vmcs.geodesic_cell_radii, vmcs-geodesic and vmcs-geodesic-yield
                        ("Geodesic cell")

    Each runs docs/calibration/STUDY.yaml (forest, urban, boxes) and STUDY-real.yaml (the real
    indoor map) through vmcs.sweep (in this process) on seeds disjoint from every reported
    experiment (checked: the run seeds of docs/experiments/*.yaml are listed with `vmcs sweep
    --list`), then prints per value the completed missions and obstacle collisions, and the
    value the objective picks: the most completed missions over all runs of a value among the
    safe values: no obstacle collision in any run, and in every run a minimum obstacle
    clearance of more than half the UV's body radius. Ties: the study's tie-break
    (obstacle-horizon: the shorter horizon; geodesic-cell: the larger cell, which costs less).
    @p root: the project's source tree (default: the current folder). Returns the exit status.
    """
    root = os.path.abspath(root or os.getcwd())
    ap = argparse.ArgumentParser(prog=prog, description=beyond_main.__doc__.splitlines()[0])
    ap.add_argument("--study", choices=sorted(BEYOND_STUDIES), default="obstacle-horizon", help="what to calibrate")
    ap.add_argument("--vmcs", default=os.path.join(root, "build", "bin", "vmcs"),
                    help="the vmcs binary (lists run seeds; the sweeps run in this process)")
    ap.add_argument("--work", default=None, help="folder for the sweeps' JSON lines (default calibration-STUDY)")
    ap.add_argument("--reuse", action="store_true", help="read the JSON lines already in --work")
    a = ap.parse_args(argv)
    key, label, larger_wins, zero_label = BEYOND_STUDIES[a.study]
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
                os.remove(out)  # written by this command
            try:
                sweep_in_process(name, path, out, os.cpu_count() or 1)
            except RuntimeError as e:
                print(f"{prog}: {e}", file=sys.stderr)
                return 1
        if not os.path.exists(out):
            print(f"{prog}: {out}: no JSON lines to reuse (run without --reuse)", file=sys.stderr)
            return 2
        rows += read_rows(out)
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
