#!/usr/bin/python3
"""Fails when a registered test carries none of the project's labels (tests/CMakeLists.txt).

Jobs select tests by label (the sanitizer job runs -L 'unit|golden|process|python'), so a
test without one would silently run in none of them.

Usage: check_labels.py CTEST BUILD_DIR
"""
import json
import subprocess
import sys

KNOWN = {"unit", "golden", "process", "slow", "python", "pipeline", "lint", "toolchain", "slurm"}


def unlabelled(tests):
    """(name, labels) of each test whose labels include none of KNOWN, and of each unknown label."""
    bad = []
    for t in tests:
        labels = []
        for p in t.get("properties", []):
            if p.get("name") == "LABELS":
                labels = list(p.get("value", []))
        if not set(labels) & KNOWN or set(labels) - KNOWN:
            bad.append((t["name"], labels))
    return bad


def main(argv):
    if len(argv) != 3:
        print(__doc__.strip().splitlines()[-1], file=sys.stderr)
        return 2
    out = subprocess.run([argv[1], "--test-dir", argv[2], "--show-only=json-v1"], capture_output=True, text=True,
                         check=True).stdout
    tests = json.loads(out)["tests"]
    bad = unlabelled(tests)
    for name, labels in bad:
        print(f"{name}: labels {labels or 'none'}; expected one or more of {sorted(KNOWN)} and no other",
              file=sys.stderr)
    if bad:
        return 1
    counts = {}
    for t in tests:
        for p in t.get("properties", []):
            if p.get("name") == "LABELS":
                for label in p["value"]:
                    counts[label] = counts.get(label, 0) + 1
    print(f"{len(tests)} tests, every one labelled: " + ", ".join(f"{k} {counts[k]}" for k in sorted(counts)))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
