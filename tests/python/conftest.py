"""Fixtures of the Python package's tests: the CLI beside the package, the source tree."""

import os
import subprocess
from pathlib import Path

import pytest


@pytest.fixture(scope="session")
def source() -> Path:
    return Path(os.environ.get("VMCS_SOURCE", Path(__file__).resolve().parents[2]))


@pytest.fixture(scope="session")
def cli():
    """Runs the vmcs CLI built beside the package; returns the CompletedProcess."""
    exe = os.path.abspath(os.environ.get("VMCS_BIN", "build/bin/vmcs"))

    # Under ASan the tests' interpreter preloads the sanitizer runtime; the CLI links its own.
    env = {k: v for k, v in os.environ.items() if k != "LD_PRELOAD"}

    def run(*args, check=True, cwd=None):
        p = subprocess.run([exe, *map(str, args)], capture_output=True, text=True, cwd=cwd, env=env)
        if check and p.returncode != 0:
            raise AssertionError(f"vmcs {' '.join(map(str, args))} exited {p.returncode}:\n{p.stdout}\n{p.stderr}")
        return p

    return run
