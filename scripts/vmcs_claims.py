#!/usr/bin/python3
"""Verdicts on the paper's claims for a reproduction data folder: python3 -m vmcs.claims.

A thin command line over the vmcs package (the rules are python/vmcs/claims.py). It needs
the package on PYTHONPATH (PYTHONPATH=build/python after scripts/setup.sh) or installed
(cmake --install build); not its compiled extension.

  PYTHONPATH=build/python scripts/vmcs_claims.py DATA [--n-boot N] [--seed S]
"""
import os
import sys

try:
    from vmcs.claims import main
except ModuleNotFoundError as e:
    if (e.name or "").split(".")[0] != "vmcs":
        raise
    sys.exit(f"{os.path.basename(__file__)}: {e}: put the vmcs package on PYTHONPATH (PYTHONPATH=build/python "
             "after scripts/setup.sh; rebuild if it lacks the module) or install it (cmake --install build)")

if __name__ == "__main__":
    sys.exit(main(prog="scripts/vmcs_claims.py"))
