"""How the thin command lines in scripts/ run a command of the vmcs package.

Each script there is one call: run("vmcs.claims") imports the module and calls its main()
with the script's name as prog. The package must be on PYTHONPATH (PYTHONPATH=build/python
after scripts/setup.sh) or installed (cmake --install build); without it the script says so
in one line and exits 1. (A script's own folder is on sys.path when Python runs it, so this
module is found without any sys.path edit.)
"""
import importlib
import os
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))  # the project's source tree


def run(module, function="main", **kwargs):
    """Calls @p module's @p function(prog=scripts/NAME, **kwargs) and returns its exit status."""
    prog = "scripts/" + os.path.basename(sys.argv[0])
    try:
        mod = importlib.import_module(module)
    except ModuleNotFoundError as e:
        if (e.name or "").split(".")[0] != "vmcs":
            raise
        sys.exit(f"{prog}: {e}: put the vmcs package on PYTHONPATH (PYTHONPATH=build/python after scripts/setup.sh; "
                 "rebuild if it lacks the module) or install it (cmake --install build)")
    return getattr(mod, function)(prog=prog, **kwargs)
