"""``python3 -m vmcs``: what this module is and where it runs from."""

import sys

import vmcs

print(f"vmcs Python package at {vmcs.__file__}")
print(f"  schemes: {', '.join(vmcs.scheme_names())}")
print(f"  planners: {', '.join(vmcs.planner_names())}")
print("  python3 -m vmcs.bench   stepping overhead from Python (docs/python.md)")
sys.exit(0)
