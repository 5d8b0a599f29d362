#!/usr/bin/python3
"""Figures and verdicts of the paper's evaluation (OUT/results.md, OUT/results/*.png) from
the data folder of scripts/reproduce.sh: python3 -m vmcs.report.

A thin command line over the vmcs package (python/vmcs/report.py). It needs the package on
PYTHONPATH (PYTHONPATH=build/python after scripts/setup.sh) or installed (cmake --install
build); not its compiled extension (scripts/reproduce.sh runs it from the source tree).

  PYTHONPATH=build/python scripts/plot_results.py --data DATA --out OUT [--wall-s S] [--title-note TEXT]
"""
import sys

from vmcs_command import run

if __name__ == "__main__":
    sys.exit(run("vmcs.report"))
