"""``python3 -m vmcs``: what this module is and where it runs from."""

import sys

import vmcs

print(f"vmcs Python package at {vmcs.__file__}")
print(f"  schemes: {', '.join(vmcs.scheme_names())}")
print(f"  planners: {', '.join(vmcs.planner_names())}")
print("  python3 -m vmcs.bench   stepping overhead from Python (docs/python.md)")
print("  python3 -m vmcs.results FILE --by KEY   counts per cell of sweep rows (safe completions, collisions)")
print("  python3 -m vmcs.claims DATA, -m vmcs.faults DATA, -m vmcs.report --data DATA --out OUT,")
print("  python3 -m vmcs.calibration COMMAND --root SOURCE   the analysis (docs/python.md, \"Analysis of results\")")
sys.exit(0)
