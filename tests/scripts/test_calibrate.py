"""scripts/calibrate.py (vmcs.calibration) end to end on a tiny study (run by CTest with the
vmcs binary and the package with its compiled extension: the sweeps run in-process).

Usage: PYTHONPATH=build/python /usr/bin/python3 test_calibrate.py VMCS_EXE SOURCE_DIR SCRATCH_DIR
Two trials (the previous defaults and the issue's hand-found set, which the study always
runs first), one seed per experiment cell, 30 s robustness runs: the study file, resuming,
the report, the best overlay and the seed-disjointness check, not the numbers.
"""
import json
import os
import shutil
import sqlite3
import subprocess
import sys
import unittest

VMCS, SRC, SCRATCH = sys.argv[1:4]
PY = "/usr/bin/python3"
CAL = os.path.join(SRC, "scripts", "calibrate.py")
STUDY = os.path.join(SCRATCH, "study.db")


def calibrate(*args):
    return subprocess.run([PY, CAL, *args, "--study", STUDY, "--vmcs", VMCS, "--seeds", "1", "--hour-s", "30",
                           "--jobs", "2", "--work", os.path.join(SCRATCH, "work")], capture_output=True, text=True)


def setUpModule():
    shutil.rmtree(SCRATCH, ignore_errors=True)
    os.makedirs(SCRATCH)


class Study(unittest.TestCase):
    def test_study_resume_report_best_disjoint(self):
        r = calibrate("study", "--trials", "2")
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertIn("trial 0 (1/2)", r.stderr)  # the progress line
        self.assertIn("robustness run skipped: arrivals 600 > bound 441", r.stderr)  # C_max 100 cannot carry it
        con = sqlite3.connect(STUDY)
        states = [s for (s,) in con.execute("SELECT state FROM trials ORDER BY number")]
        self.assertEqual(states, ["COMPLETE", "COMPLETE"])
        attrs = dict(con.execute("SELECT key, value_json FROM trial_user_attributes WHERE trial_id = "
                                 "(SELECT trial_id FROM trials WHERE number = 1)").fetchall())
        claims = json.loads(attrs["claims"])
        self.assertEqual(len(claims), 10)
        for c in claims.values():
            self.assertIn(c["verdict"], ("holds", "does not hold", "untestable"))
            self.assertTrue(0.0 <= c["score"] <= 1.0)
        con.close()
        again = calibrate("study", "--trials", "2")  # resumes: nothing left to run
        self.assertEqual(again.returncode, 0, again.stderr)
        self.assertIn("2 trials done, 0 to run", again.stderr)
        out = os.path.join(SCRATCH, "docs")
        os.makedirs(out)
        rep = calibrate("report", "--out", out)
        self.assertEqual(rep.returncode, 0, rep.stderr)
        text = open(os.path.join(out, "calibration.md")).read()
        for s in ("## The objective", "## Best trials", "previous defaults", "## Verdict rules", "## Optimisation history"):
            self.assertIn(s, text)
        self.assertTrue(os.path.getsize(os.path.join(out, "calibration", "history.png")) > 1000)
        best = calibrate("best")
        self.assertEqual(best.returncode, 0, best.stderr)
        self.assertIn("capacity:", best.stdout)
        # The reporting seeds of a (reduced) reproduction are not the study's.
        data = os.path.join(SCRATCH, "data")
        os.makedirs(data)
        for name in ("fig9", "fig8"):
            exp = os.path.join(SRC, "docs", "experiments", f"{name}.yaml")
            r = subprocess.run([VMCS, "sweep", exp, "--list"], capture_output=True, text=True, check=True)
            with open(os.path.join(data, f"{name}.jsonl"), "w") as f:
                f.write(r.stdout)
        dis = calibrate("check-disjoint", data)
        self.assertEqual(dis.returncode, 0, dis.stdout + dis.stderr)
        self.assertIn(" 0 shared", dis.stdout)

    def test_missing_study_and_binary_exit_two(self):
        r = subprocess.run([PY, CAL, "best", "--study", os.path.join(SCRATCH, "none.db"), "--vmcs", VMCS],
                           capture_output=True, text=True)
        self.assertEqual(r.returncode, 2)
        self.assertIn("none.db: no such study", r.stderr)
        r = subprocess.run([PY, CAL, "study", "--vmcs", "/no/vmcs"], capture_output=True, text=True)
        self.assertEqual(r.returncode, 2)
        self.assertIn("/no/vmcs: not an executable", r.stderr)


if __name__ == "__main__":
    unittest.main(argv=sys.argv[:1], verbosity=2)
