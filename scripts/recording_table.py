#!/usr/bin/env python3
"""The table of recording sizes and costs in docs/recording.md ("Size"), measured.

Usage: scripts/recording_table.py --vmcs build/bin/vmcs [--root .]

Runs three missions with and without `--record` (the default mission, the shipped forest, the
paper's one-hour robustness run, docs/scenarios/robustness-1h.yaml) and prints a Markdown table:
frames, the sizes of recording.bin and obstacles.bin, the wall time and the peak memory (maximum
resident set) of each run with and without the recording. Sizes and frames are exact (same
seed, same bytes); times and memory are this machine's, one run each (docs.examples masks them).
"""
import argparse
import json
import os
import subprocess
import sys
import tempfile
import time

RUNS = [  # (label, scenario relative to the tree or None for the default mission)
    ("default mission (10 UVs, {t} s)", None),
    ("forest (10 UVs, {t} s)", "maps/forest.yaml"),
    ("one hour (20 UVs, {targets} targets)", "docs/scenarios/robustness-1h.yaml"),
]


def timed(cmd):
    """Runs @cmd; returns (wall s, peak resident KiB) of that one child."""
    t0 = time.perf_counter()
    p = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    _, status, usage = os.wait4(p.pid, 0)
    wall = time.perf_counter() - t0
    err = p.stderr.read().decode(errors="replace")
    p.stderr.close()
    if os.waitstatus_to_exitcode(status) != 0:
        raise RuntimeError(f"{' '.join(cmd)}: exit {os.waitstatus_to_exitcode(status)}: {err.strip()[-300:]}")
    return wall, usage.ru_maxrss


def grouped(n):
    """@n with thin groups of three digits, as the docs write them (36 001)."""
    return f"{n:,}".replace(",", " ")


def frames_of(run_dir):
    """The frame count of a recording (recording.json's header)."""
    with open(os.path.join(run_dir, "recording.json"), encoding="utf-8") as f:
        return json.load(f)["frames"]


def table(vmcs, root):
    lines = ["| run | frames | recording.bin | obstacles.bin | run time with / without `--record` | "
             "peak memory with / without |", "|---|---|---|---|---|---|"]
    with tempfile.TemporaryDirectory(prefix="vmcs-recording-table-") as tmp:
        for k, (label, scenario) in enumerate(RUNS):
            base = [vmcs, "run"] + ([os.path.join(root, scenario)] if scenario else []) + ["-q"]
            rec, plain = os.path.join(tmp, f"r{k}"), os.path.join(tmp, f"p{k}")
            t_rec, m_rec = timed(base + ["--record", "-o", rec])
            t_plain, m_plain = timed(base + ["-o", plain])
            with open(os.path.join(rec, "summary.json"), encoding="utf-8") as f:
                summary = json.load(f)
            text = label.format(t=f"{summary['sim_time_s']:g}", targets=grouped(summary["num_targets"]))
            frames, b = grouped(frames_of(rec)), os.path.getsize(os.path.join(rec, "recording.bin"))
            obstacles = os.path.getsize(os.path.join(rec, "obstacles.bin"))
            lines.append(f"| {text} | {frames} | {grouped(b)} B | {grouped(obstacles)} B | "
                         f"{t_rec:.2g} s / {t_plain:.2g} s | {m_rec / 1024:.0f} MB / {m_plain / 1024:.0f} MB |")
    return "\n".join(lines)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--vmcs", default="build/bin/vmcs", help="the vmcs binary (default build/bin/vmcs)")
    ap.add_argument("--root", default=os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."),
                    help="the source tree (default: this script's)")
    a = ap.parse_args(argv)
    if not os.access(a.vmcs, os.X_OK):
        print(f"recording_table.py: --vmcs: {a.vmcs} is not an executable", file=sys.stderr)
        return 2
    try:
        print(table(os.path.abspath(a.vmcs), os.path.abspath(a.root)))
    except RuntimeError as e:
        print(f"recording_table.py: {e}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
