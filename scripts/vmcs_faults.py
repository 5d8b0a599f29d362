#!/usr/bin/python3
"""Verdicts on fault tolerance for a reproduction data folder: python3 -m vmcs.faults.

A thin command line over the vmcs package (the rule is python/vmcs/faults.py). It needs the
package on PYTHONPATH (PYTHONPATH=build/python after scripts/setup.sh) or installed
(cmake --install build); not its compiled extension.

  PYTHONPATH=build/python scripts/vmcs_faults.py DATA
"""
import sys

from vmcs_command import run

if __name__ == "__main__":
    sys.exit(run("vmcs.faults"))
