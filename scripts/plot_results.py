#!/usr/bin/python3
"""Figures and verdicts of the paper's evaluation (OUT/results.md, OUT/results/*.png) from
the data folder of scripts/reproduce.sh: python3 -m vmcs.report.

A thin command line over the vmcs package (python/vmcs/report.py). It needs the package on
PYTHONPATH (PYTHONPATH=build/python after scripts/setup.sh) or installed (cmake --install
build); not its compiled extension (scripts/reproduce.sh runs it from the source tree).

  PYTHONPATH=build/python scripts/plot_results.py --data DATA --out OUT [--wall-s S] [--title-note TEXT]
"""
import os
import sys

try:
    from vmcs.report import main
except ModuleNotFoundError as e:
    if (e.name or "").split(".")[0] != "vmcs":
        raise
    sys.exit(f"{os.path.basename(__file__)}: {e}: put the vmcs package on PYTHONPATH (PYTHONPATH=build/python "
             "after scripts/setup.sh; rebuild if it lacks the module) or install it (cmake --install build)")

if __name__ == "__main__":
    sys.exit(main(prog="scripts/plot_results.py"))
