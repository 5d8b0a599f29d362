#!/usr/bin/python3
"""Verdicts on the paper's claims for a reproduction data folder: python3 -m vmcs.claims.

A thin command line over the vmcs package (the rules are python/vmcs/claims.py). It needs
the package on PYTHONPATH (PYTHONPATH=build/python after scripts/setup.sh) or installed
(cmake --install build); not its compiled extension.

  PYTHONPATH=build/python scripts/vmcs_claims.py DATA [--n-boot N] [--seed S]
"""
import sys

from vmcs_command import run

if __name__ == "__main__":
    sys.exit(run("vmcs.claims"))
