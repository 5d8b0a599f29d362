#!/usr/bin/python3
"""Calibrate a setting the paper does not have on the cluttered worlds (docs/calibration.md,
docs/calibration/notes.md): vmcs.calibration.beyond_main, with this project's files.

A thin command line over the vmcs package (python/vmcs/calibration.py). It needs the package
on PYTHONPATH (PYTHONPATH=build/python after scripts/setup.sh) or installed (cmake --install
build), with its compiled extension (the sweeps run in this process), and the vmcs binary
(--vmcs) to list run seeds.

  PYTHONPATH=build/python scripts/calibrate_beyond.py [--study NAME] [--vmcs build/bin/vmcs] [--work DIR] [--reuse]
"""
import sys

from vmcs_command import ROOT, run

if __name__ == "__main__":
    sys.exit(run("vmcs.calibration", "beyond_main", root=ROOT))
