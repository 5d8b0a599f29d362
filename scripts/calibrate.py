#!/usr/bin/python3
"""Calibration study: one parameter set for every paper figure, chosen by Optuna
(docs/calibration.md): python3 -m vmcs.calibration, with --root this project.

A thin command line over the vmcs package (python/vmcs/calibration.py). It needs the package
on PYTHONPATH (PYTHONPATH=build/python after scripts/setup.sh) or installed (cmake --install
build); `study`, `sensitivity` and `all` also its compiled extension (the sweeps run in this
process), and the vmcs binary (--vmcs) for the robustness runs and `vmcs sweep --list`.

  PYTHONPATH=build/python scripts/calibrate.py {all,study,sensitivity,report,best,check-disjoint} [options]
"""
import sys

from vmcs_command import ROOT, run

if __name__ == "__main__":
    sys.exit(run("vmcs.calibration", root=ROOT))
