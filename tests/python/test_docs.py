"""docs/python.md's tour runs as written (scripts/python_tour.py executes its blocks)."""

import subprocess
import sys


def test_the_tour_runs(source, tmp_path):
    p = subprocess.run([sys.executable, str(source / "scripts/python_tour.py"), str(tmp_path)], capture_output=True,
                       text=True, timeout=600)
    assert p.returncode == 0, p.stdout + p.stderr
    assert p.stdout.count("--- tour block") == 5
    assert (tmp_path / "python-k-of-t.png").stat().st_size > 10_000
    assert "maps/forest.yaml: uvs.count: expected an integer in [1, 100000], got 0" in p.stdout
