#!/usr/bin/python3
"""Calibration study: one parameter set for every paper figure, chosen by Optuna.

The paper leaves D_c, D_m, the gains, C_max, C_thresh, the pickup and station distances,
the eq. 6 cap, the start spread, D_c's relation to W_max and the strain ratio kappa to the
reader. This script searches them jointly against all of the paper's claims at once:

- each trial writes one overlay (the trial's values over docs/scenarios/default.yaml),
  runs the paper's experiments through `vmcs sweep` (Fig. 8, 9, 10a-c; docs/experiments/)
  at a reduced seed count and the robustness run (Fig. 11/12) shortened to --hour-s, on
  CALIBRATION seeds, and scores the claims with scripts/vmcs_claims.py;
- the objective (docs/calibration.md) is the sum of the claims' point-estimate scores
  (each in [0, 1]) plus twice the VMCS completion rate of the batch experiments;
- the study lives in an SQLite file, so an interrupted study resumes where it stopped
  (same --study, same command); TPE is seeded, so a fresh study repeats its proposals.

Calibration seeds and reporting seeds are disjoint by construction: the sweeps run with
experiment seed + CALIBRATION_SEED_OFFSET (every run seed derives from the experiment
seed and the run number), the robustness runs with seeds 1.. (the report uses 1001..).
`--check-disjoint DATA` verifies it against a reproduction's data folder.

Usage:
  scripts/calibrate.py all     [options]                  # study, sensitivity, report: the whole calibration
  scripts/calibrate.py study   [--trials N] [--seeds S] [--hour-s T] [--study FILE] [--work DIR]
  scripts/calibrate.py sensitivity [--study FILE] ...   # grid of the two most important parameters, +/- each one
  scripts/calibrate.py report  [--study FILE] --out docs/   # docs/calibration.md and its figures
  scripts/calibrate.py best    [--study FILE]             # the best trial's overlay as YAML
  scripts/calibrate.py check-disjoint DATA [--study FILE]
"""
import argparse
import copy
import json
import math
import os
import shutil
import subprocess
import sys
import time

import yaml

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
sys.path.insert(0, HERE)
import vmcs_claims  # noqa: E402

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


def run_paper_experiments(vmcs, overlay, work, seeds, hour_s, hour_seeds, jobs, seed_offset):
    """Runs the paper's experiments for @p overlay into @p work (the layout vmcs_claims reads).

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
        r = subprocess.run([vmcs, "sweep", exp_path, "-o", out, "-q", "-j", str(jobs)], capture_output=True, text=True)
        if r.returncode != 0:
            raise RuntimeError(f"{name}: {r.stderr.strip()}")
    hour = deep_merge(read_yaml(os.path.join(ROOT, "docs", "scenarios", "robustness-1h.yaml")), overlay)
    hour.setdefault("time", {})["timeout_s"] = hour_s
    hour_path = os.path.join(work, "robustness.yaml")
    write_yaml(hour_path, hour)
    # The round-trip bound first (a 2.1 s run reports it): a schedule the swarm cannot carry
    # piles up targets whatever the controller, so such a trial gets no Fig. 11/12 data
    # (score 0) instead of a long run that only shows the pile-up.
    probe = os.path.join(work, "bound")
    r = subprocess.run([vmcs, "run", hour_path, "-d", "2.1", "-q", "-o", probe], capture_output=True, text=True)
    if r.returncode != 0:
        raise RuntimeError(f"robustness: {r.stderr.strip()}")
    with open(os.path.join(probe, "summary.json")) as f:
        bound = json.load(f)
    shutil.rmtree(probe, ignore_errors=True)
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
        p = os.path.join(a.data, f"{name}.jsonl")
        if os.path.exists(p):
            with open(p) as f:
                reported |= {json.loads(line)["seed"] for line in f if line.strip()}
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


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("command", choices=["all", "study", "sensitivity", "report", "best", "check-disjoint"])
    ap.add_argument("data", nargs="?", help="check-disjoint: a reproduction's data folder")
    ap.add_argument("--study", default=os.path.join(ROOT, "docs", "calibration", "study.db"),
                    help="Optuna SQLite study file (resumed if it exists)")
    ap.add_argument("--trials", type=int, default=120, help="total trials of the study (default 120)")
    ap.add_argument("--seeds", type=int, default=10, help="seeds per experiment cell in a trial (default 10)")
    ap.add_argument("--hour-s", type=float, default=3600.0, help="robustness run length in a trial, s (default 3600)")
    ap.add_argument("--jobs", type=int, default=os.cpu_count() or 1, help="threads (default: all cores)")
    ap.add_argument("--work", default=os.path.join("/tmp", f"vmcs-calibrate-{os.getpid()}"), help="scratch folder")
    ap.add_argument("--keep", action="store_true", help="keep each trial's data folder")
    ap.add_argument("--vmcs", default=os.path.join(ROOT, "build", "bin", "vmcs"))
    ap.add_argument("--out", default=os.path.join(ROOT, "docs"), help="report: folder of calibration.md")
    a = ap.parse_args()
    if not os.access(a.vmcs, os.X_OK):
        print(f"calibrate: {a.vmcs}: not an executable (build first: scripts/setup.sh)", file=sys.stderr)
        return 2
    if a.command in ("sensitivity", "report", "best", "check-disjoint") and not os.path.exists(a.study):
        print(f"calibrate: {a.study}: no such study (run 'scripts/calibrate.py study' first)", file=sys.stderr)
        return 2
    if a.command == "check-disjoint" and not a.data:
        print("calibrate: check-disjoint needs the data folder of a reproduction", file=sys.stderr)
        return 2
    os.makedirs(os.path.dirname(os.path.abspath(a.study)), exist_ok=True)
    if a.command == "study":
        return cmd_study(a)
    if a.command == "all":
        import calibration_report
        for step in (cmd_study, cmd_sensitivity):
            rc = step(a)
            if rc:
                return rc
        return calibration_report.write(a, open_study(a.study, create=False), importances)
    if a.command == "sensitivity":
        return cmd_sensitivity(a)
    if a.command == "best":
        return cmd_best(a)
    if a.command == "check-disjoint":
        return cmd_check_disjoint(a)
    import calibration_report
    return calibration_report.write(a, open_study(a.study, create=False), importances)


if __name__ == "__main__":
    sys.exit(main())
