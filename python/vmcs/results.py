"""The rows of ``vmcs sweep`` (sweep.jsonl files), read by one rule for every analysis.

A sweep writes one JSON object per line and run (docs/outputs.md, docs/sweeps.md):
``run``, ``scheme``, ``seed``, ``params``, the experiment's ``experiment``,
``experiment_seed`` and ``experiment_fingerprint``, then the run's metrics. A run that failed
is written too, as its identity, ``"failed": true`` and the ``error`` (the sweep keeps
going; ``--resume`` runs it again and appends the new row). Every reader of sweep rows in
the package (:mod:`vmcs.claims`, :mod:`vmcs.faults`, :mod:`vmcs.report`,
:mod:`vmcs.calibration`) reads them with :func:`read_rows`. Pure Python (no numpy, no
compiled extension).

The rule
--------
* A run is (``experiment``, ``experiment_fingerprint``, ``run``); a row without
  ``experiment`` counts as experiment "vmcs", one without a fingerprint as "none".
* Failed and repeated runs: a failed row gives way to a later row of its run (``--resume``
  ran it again), and never replaces a finished one. A finished run met twice (a shard merged
  twice, a copied file) is kept once when both rows agree but for timing (``wall_time_s``,
  ``cpu_time_s``, ``real_time_factor``), and refused (:class:`ResultsError`) when they
  differ. Rows of two versions (fingerprints) of one experiment are refused, and so is a
  file given twice.
* :func:`read_rows` returns the finished runs only (a failed run is no sample of any
  metric) and says on stderr how many runs it left out and why the first failed;
  ``failed=True`` keeps them, each run once (e.g. to list the seeds a sweep ran).
* Rows come sorted by (experiment, run): a sweep writes them in the order its runs finish
  (thread timing), so every statistic, the bootstrap's resampling included, sees the same
  order on every machine.

This is the rule of the C++ reader (experiments::readResultRows, which ``vmcs db`` and
``vmcs sweep --db`` use), with four differences, all for reading data that is still being
written or was written by hand:

* a row without ``run`` (synthetic data, a hand-made file) has no identity: it is kept as
  it is and never merged with another; C++ refuses it (its database needs the index);
* a last line that is not JSON (cut by an interrupted sweep) is skipped, with a message;
  C++ refuses the file. Any other line that is not a JSON object is refused by both;
* the types of the metric fields are not checked (C++ checks the columns it writes);
* C++ keeps the file order and returns failed rows (the database stores them, flagged).
"""
import json
import os
import sys

__all__ = ["ResultsError", "TIMING_FIELDS", "is_failed", "run_id", "read_rows", "is_safe_completion", "cell_table",
           "main"]

#: The fields two executions of one run may differ in (the machine, its load, the clock).
TIMING_FIELDS = ("wall_time_s", "cpu_time_s", "real_time_factor")


class ResultsError(ValueError):
    """A results file that breaks the rule (a repeated run that differs, two versions of an
    experiment, a line that is not a sweep row); the message names the file and line."""


def is_failed(row):
    """True for the row of a run that failed (``"failed": true``: its error, no results)."""
    return bool(row.get("failed"))


def run_id(row):
    """(experiment, fingerprint, run) of a sweep row; None for a row without ``run``."""
    if "run" not in row:
        return None
    return (row.get("experiment", "vmcs"), row.get("experiment_fingerprint", "none"), row["run"])


def _without_timing(row):
    return {k: v for k, v in row.items() if k not in TIMING_FIELDS}


def _paths(paths):
    if isinstance(paths, (str, bytes, os.PathLike)):
        return [os.fspath(paths)]
    return [os.fspath(p) for p in paths]


def _sort_key(row):
    return (str(row.get("experiment", "")), row.get("run", 0))


def read_rows(paths, failed=False, quiet=False):
    """The sweep rows of one JSON-lines file (or several: the shards of a sweep), by the
    module's rule: each run once, failed runs left out unless @failed, sorted by
    (experiment, run).

    @paths: a file path, or a list of them (a missing file is skipped). Returns None when no
    file exists (a missing experiment is no error: its claims are untestable). @quiet: no
    messages on stderr (a skipped cut line, the failed runs left out). Raises ResultsError
    (a ValueError) where the rule refuses the data.
    """
    files = [p for p in _paths(paths) if os.path.exists(p)]
    if not files:
        return None
    rows, where, index = [], {}, {}  # kept rows; run id -> (file: line, position in rows)
    fingerprint_of = {}  # experiment -> the fingerprint first seen
    seen_files = set()
    for path in files:
        real = os.path.realpath(path)
        if real in seen_files:
            raise ResultsError(f"{path}: given twice; expected each results file once")
        seen_files.add(real)
        with open(path, encoding="utf-8") as f:
            lines = [(n, line) for n, line in enumerate(f, 1) if line.strip()]
        for k, (n, line) in enumerate(lines):
            at = f"{path}: line {n}"
            try:
                row = json.loads(line)
            except json.JSONDecodeError:
                if k == len(lines) - 1:  # a line cut by an interrupted sweep: skip it, say so
                    if not quiet:
                        print(f"vmcs.results: {path}: skipping a cut last line", file=sys.stderr)
                    continue
                raise ResultsError(f"{at}: expected a JSON result row") from None
            if not isinstance(row, dict):
                raise ResultsError(f"{at}: expected a vmcs sweep row (a JSON object: run, scheme, ...)")
            rid = run_id(row)
            if rid is None:  # no identity: a sample of its own
                rows.append(row)
                continue
            if not isinstance(rid[2], int) or isinstance(rid[2], bool):
                raise ResultsError(f"{at}: run: expected an integer run index, got {rid[2]!r}")
            name, fp = rid[0], rid[1]
            known = fingerprint_of.setdefault(name, fp)
            if known != fp:
                raise ResultsError(f"{at}: experiment '{name}' with fingerprint {fp}, but earlier rows have {known}; "
                                   "expected results of one version of each experiment (rerun the changed one)")
            if rid not in index:
                index[rid] = len(rows)
                where[rid] = at
                rows.append(row)
                continue
            kept = rows[index[rid]]
            if is_failed(row) and not is_failed(kept):
                continue  # a failed row never replaces a finished one
            if is_failed(kept):
                rows[index[rid]] = row  # run again (--resume): the later row stands for the run
                where[rid] = at
                continue
            if _without_timing(kept) != _without_timing(row):
                raise ResultsError(f"{at}: run {rid[2]} of '{name}' differs from the same run at {where[rid]}; "
                                   "expected one result per run")
            # the same result again: counted once
    if not failed:
        left_out = [r for r in rows if is_failed(r)]
        if left_out and not quiet:
            first = left_out[0]
            print(f"vmcs.results: {', '.join(files)}: leaving out {len(left_out)} failed run(s) "
                  f"(e.g. run {first.get('run')}: {first.get('error', '?')})", file=sys.stderr)
        rows = [r for r in rows if not is_failed(r)]
    return sorted(rows, key=_sort_key)


def is_safe_completion(row):
    """A completed run with no collision of any kind: no UV-obstacle collision, no UV-UV contact."""
    return bool(row.get("completed")) and row.get("collisions", 0) == 0 and row.get("uv_contacts", 0) == 0


def _cell_value(row, key):
    if key == "scheme":
        return row.get("scheme", "?")
    params = row.get("params", {})
    if key not in params:
        return "(base)"  # the experiment does not vary it: the base scenario's value
    v = params[key]
    return os.path.basename(v) if key == "world.map" else str(v)


def cell_table(rows, by):
    """A Markdown table of @rows (sweep rows, as read_rows() returns them) per cell of the
    parameters @by (keys of ``params``, or ``scheme``; ``world.map`` shows the file name):
    runs, completed, safe completions (is_safe_completion), UV-obstacle collision events and
    the runs with any, UV-UV contacts and the runs with any. Cells in sorted order. Counts
    only: no statistic (the runs of two cells of one sweep are unpaired, docs/sweeps.md)."""
    cells = {}
    for r in rows:
        cells.setdefault(tuple(_cell_value(r, k) for k in by), []).append(r)
    head = "| " + " | ".join(by) + " | runs | completed | safe completions | obstacle collisions (runs) | " \
           "UV-UV contacts (runs) |"
    lines = [head, "|" + "---|" * (len(by) + 5)]
    for cell in sorted(cells):
        rs = cells[cell]
        col = sum(r.get("collisions", 0) for r in rs)
        con = sum(r.get("uv_contacts", 0) for r in rs)
        lines.append("| " + " | ".join(cell) + f" | {len(rs)} | {sum(1 for r in rs if r.get('completed'))} | "
                     f"{sum(1 for r in rs if is_safe_completion(r))} | "
                     f"{col} ({sum(1 for r in rs if r.get('collisions', 0) > 0)}) | "
                     f"{con} ({sum(1 for r in rs if r.get('uv_contacts', 0) > 0)}) |")
    return "\n".join(lines)


def main(argv=None):
    """``python3 -m vmcs.results FILE... --by KEY...``: the counts of cell_table() per cell."""
    import argparse
    ap = argparse.ArgumentParser(prog="python3 -m vmcs.results",
                                 description="Counts per cell of sweep rows: runs, completed, safe completions, "
                                             "collisions, UV-UV contacts (a Markdown table).")
    ap.add_argument("files", nargs="+", help="sweep JSON lines (the shards of one sweep, or several sweeps)")
    ap.add_argument("--by", nargs="+", default=["scheme"],
                    help="params keys (or scheme) whose values make a cell (default: scheme)")
    a = ap.parse_args(argv)
    try:
        rows = read_rows(a.files)
    except ResultsError as e:
        print(f"python3 -m vmcs.results: {e}", file=sys.stderr)
        return 2
    if rows is None:
        print(f"python3 -m vmcs.results: {', '.join(a.files)}: no such file", file=sys.stderr)
        return 2
    print(cell_table(rows, a.by))
    return 0


if __name__ == "__main__":
    sys.exit(main())
