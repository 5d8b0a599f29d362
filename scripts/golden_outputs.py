#!/usr/bin/python3
"""Golden outputs: run a fixed set of missions and a sweep, and fingerprint what they write.

Refactors must not change what a run computes. This script runs the shipped scenarios
(open space, every scheme, a continuous schedule, a cluttered map with a recording, an
extra mapping) and a small sweep, then hashes every output file with wall-clock fields
removed. `--write FILE` stores the fingerprints; `--check FILE` compares and names each
output that differs. Fingerprints depend on the compiler and libm: regenerate them (and
say why in the commit) when a change is meant to alter results.

Usage: golden_outputs.py --vmcs build/bin/vmcs (--write F | --check F) [--keep DIR]
"""
import argparse
import hashlib
import json
import os
import subprocess
import sys
import tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))

# name -> vmcs run arguments (paths relative to the project root)
RUNS = {
    "default-vmcs": [],
    "default-centralized": ["--scheme", "centralized"],
    "default-ompl": ["--scheme", "centralized-ompl"],
    "continuous-120s": ["docs/scenarios/robustness-1h.yaml", "-d", "120"],
    "previous-defaults": ["docs/scenarios/previous-defaults.yaml", "-d", "60"],
    "forest-record": ["--map", "maps/forest.bt", "--record"],
    "urban-centralized": ["--map", "maps/urban.bt", "--scheme", "centralized", "-d", "60"],
    "tx-power": ["-n", "20", "--mapping", "tx_power", "--seed", "3"],
    # Issue 33's guard, before the simulator is split into stages: the code that most needs
    # splitting (faults, radio links, sensed maps, the escape schemes, the target index).
    "faults": ["tests/golden/cases/faults.yaml"],
    "multi-wall": ["tests/golden/cases/multi-wall.yaml"],
    "sensed-ompl": ["tests/golden/cases/sensed-ompl.yaml", "--record"],
    "geodesic-yield": ["tests/golden/cases/geodesic-yield.yaml"],
    "many-targets": ["tests/golden/cases/many-targets.yaml"],
}
SWEEP = "tests/golden/sweep.yaml"

# Fields that measure the machine, not the mission.
VOLATILE = {"wall_time_s", "cpu_time_s", "real_time_factor"}


def strip(obj):
    if isinstance(obj, dict):
        return {k: strip(v) for k, v in obj.items() if k not in VOLATILE}
    if isinstance(obj, list):
        return [strip(v) for v in obj]
    return obj


def digest(data: bytes) -> str:
    return hashlib.sha256(data).hexdigest()[:16]


def fingerprint_dir(path):
    out = {}
    for name in sorted(os.listdir(path)):
        full = os.path.join(path, name)
        with open(full, "rb") as f:
            data = f.read()
        if name.endswith(".json"):
            data = json.dumps(strip(json.loads(data)), sort_keys=True).encode()
        elif name == "scenario.yaml":
            # The values, not the comments: the writer's wording may change.
            import yaml
            values = yaml.safe_load(data)
            # Files are written with absolute paths (they rerun from any folder): hash them
            # relative to the project, so every clone gets the same fingerprints.
            for key in ("map", "sensing_prior"):
                v = (values.get("world") or {}).get(key)
                if isinstance(v, str) and os.path.isabs(v) and v.startswith(ROOT + os.sep):
                    values["world"][key] = os.path.relpath(v, ROOT)
            data = json.dumps(values, sort_keys=True).encode()
        out[name] = digest(data)
    return out


def fingerprint_jsonl(path):
    rows = []
    with open(path) as f:
        for line in f:
            if line.strip():
                rows.append(strip(json.loads(line)))
    rows.sort(key=lambda r: r["run"])
    return {f"run{r['run']}": digest(json.dumps(r, sort_keys=True).encode()) for r in rows}


def collect(vmcs, work):
    prints = {}
    for name, args in RUNS.items():
        out = os.path.join(work, name)
        cmd = [vmcs, "run", "-q", "-o", out] + args
        subprocess.run(cmd, cwd=ROOT, check=True)
        prints[name] = fingerprint_dir(out)
    jsonl = os.path.join(work, "sweep.jsonl")
    subprocess.run([vmcs, "sweep", "-q", "-j", "2", "-o", jsonl, SWEEP], cwd=ROOT, check=True)
    prints["sweep"] = fingerprint_jsonl(jsonl)
    return prints


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--vmcs", required=True, help="path to the vmcs binary")
    g = ap.add_mutually_exclusive_group(required=True)
    g.add_argument("--write", help="store fingerprints in this JSON file")
    g.add_argument("--check", help="compare with fingerprints in this JSON file")
    ap.add_argument("--keep", help="write the outputs here instead of a temporary folder")
    a = ap.parse_args()
    vmcs = os.path.abspath(a.vmcs)
    if a.keep:
        os.makedirs(a.keep, exist_ok=True)
        prints = collect(vmcs, a.keep)
    else:
        with tempfile.TemporaryDirectory() as work:
            prints = collect(vmcs, work)
    if a.write:
        with open(a.write + ".tmp", "w") as f:
            json.dump(prints, f, indent=1, sort_keys=True)
            f.write("\n")
        os.replace(a.write + ".tmp", a.write)
        print(f"wrote {sum(len(v) for v in prints.values())} fingerprints to {a.write}")
        return 0
    with open(a.check) as f:
        want = json.load(f)
    bad = []
    for case in sorted(set(want) | set(prints)):
        w, g2 = want.get(case, {}), prints.get(case, {})
        for item in sorted(set(w) | set(g2)):
            if w.get(item) != g2.get(item):
                bad.append(f"{case}/{item}: expected {w.get(item)}, got {g2.get(item)}")
    for line in bad:
        print(line)
    n = sum(len(v) for v in want.values())
    print(f"{n - len(bad)}/{n} golden outputs identical" if not bad
          else f"{len(bad)} of {n} golden outputs differ")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
