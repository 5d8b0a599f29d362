"""vmcs.results (python/vmcs/results.py): the one reader of sweep rows, its rule for failed and
repeated runs (that of experiments::readResultRows) and where it differs (run by CTest).

Usage: PYTHONPATH=build/python /usr/bin/python3 test_results.py
(the package's pure-Python modules; not its compiled extension). Synthetic files only.
"""
import contextlib
import io
import json
import os
import sys
import tempfile
import unittest

from vmcs import results

ROW = {"experiment": "e", "experiment_fingerprint": "f", "scheme": "vmcs", "seed": 1, "params": {},
       "completed": True, "sim_time_s": 5.0, "wall_time_s": 0.1, "cpu_time_s": 0.1}


def row(run, **changes):
    return {**ROW, "run": run, "seed": run + 1, **changes}


def failed(run, error="maps/x.bt: cannot open"):
    return {"experiment": "e", "experiment_fingerprint": "f", "run": run, "scheme": "vmcs", "seed": run + 1,
            "params": {}, "failed": True, "completed": False, "end_reason": "failed", "error": error}


class _Files(unittest.TestCase):
    def setUp(self):
        self.dir = tempfile.mkdtemp()

    def write(self, name, rows, tail=""):
        p = os.path.join(self.dir, name)
        with open(p, "w") as f:
            for r in rows:
                f.write(json.dumps(r) + "\n")
            f.write(tail)
        return p

    def read(self, *args, **kw):
        err = io.StringIO()
        with contextlib.redirect_stderr(err):
            out = results.read_rows(*args, **kw)
        return out, err.getvalue()


class FailedRuns(_Files):
    def test_a_failed_run_gives_way_to_a_later_row_and_is_left_out_otherwise(self):
        p = self.write("s.jsonl", [row(0), failed(1), failed(2), row(2, seed=3)])
        rows, err = self.read(p)
        self.assertEqual([r["run"] for r in rows], [0, 2])
        self.assertIn("leaving out 1 failed run(s) (e.g. run 1: maps/x.bt: cannot open)", err)

    def test_a_finished_run_is_never_replaced_by_a_failed_one(self):
        p = self.write("s.jsonl", [row(0), failed(0)])
        rows, err = self.read(p)
        self.assertEqual(len(rows), 1)
        self.assertFalse(rows[0].get("failed"))
        self.assertEqual(err, "")

    def test_failed_true_keeps_each_run_once_with_its_last_failed_row(self):
        p = self.write("s.jsonl", [failed(1, "first"), row(0), failed(1, "again")])
        rows, err = self.read(p, failed=True)
        self.assertEqual([(r["run"], r.get("error")) for r in rows], [(0, None), (1, "again")])
        self.assertEqual(err, "")


class RepeatedRuns(_Files):
    def test_the_same_run_twice_is_kept_once_when_only_timing_differs(self):
        p = self.write("s.jsonl", [row(0), row(1), row(0, wall_time_s=9.0, cpu_time_s=8.0, real_time_factor=3.0)])
        rows, _ = self.read(p)
        self.assertEqual([r["run"] for r in rows], [0, 1])
        self.assertEqual(rows[0]["wall_time_s"], 0.1)  # the first row stands

    def test_the_same_run_with_other_results_is_refused_naming_both_lines(self):
        p = self.write("s.jsonl", [row(0), row(0, sim_time_s=6.0)])
        with self.assertRaises(results.ResultsError) as e:
            self.read(p)
        self.assertIn("s.jsonl: line 2: run 0 of 'e' differs from the same run at", str(e.exception))
        self.assertIn("line 1", str(e.exception))

    def test_shards_merge_and_a_file_given_twice_or_two_versions_are_refused(self):
        a = self.write("a.jsonl", [row(0), row(2)])
        b = self.write("b.jsonl", [row(1), row(2)])  # run 2 in both shards, the same result
        rows, _ = self.read([a, b])
        self.assertEqual([r["run"] for r in rows], [0, 1, 2])
        with self.assertRaises(results.ResultsError):
            self.read([a, a])
        c = self.write("c.jsonl", [row(3, experiment_fingerprint="g")])
        with self.assertRaises(results.ResultsError) as e:
            self.read([a, c])
        self.assertIn("expected results of one version of each experiment", str(e.exception))

    def test_another_experiment_is_another_run(self):
        p = self.write("s.jsonl", [row(0), row(0, experiment="other", sim_time_s=7.0)])
        rows, _ = self.read(p)
        self.assertEqual([(r["experiment"], r["run"]) for r in rows], [("e", 0), ("other", 0)])


class Reading(_Files):
    def test_sorted_by_experiment_and_run_whatever_the_finishing_order(self):
        p = self.write("s.jsonl", [row(3), row(0), row(2), row(1)])
        self.assertEqual([r["run"] for r in self.read(p)[0]], [0, 1, 2, 3])

    def test_a_missing_file_is_none_and_a_missing_shard_is_skipped(self):
        self.assertIsNone(results.read_rows(os.path.join(self.dir, "none.jsonl")))
        a = self.write("a.jsonl", [row(0)])
        self.assertEqual(len(self.read([a, os.path.join(self.dir, "none.jsonl")])[0]), 1)

    def test_rows_without_a_run_index_are_kept_as_they_are(self):
        r = {"scheme": "vmcs", "seed": 1, "params": {}, "sim_time_s": 5.0}
        p = self.write("s.jsonl", [r, r])  # synthetic data: no identity, never merged
        self.assertEqual(len(self.read(p)[0]), 2)

    def test_a_cut_last_line_is_skipped_any_other_bad_line_refused(self):
        p = self.write("s.jsonl", [row(0)], tail='{"run": 1, "sch')
        rows, err = self.read(p)
        self.assertEqual(len(rows), 1)
        self.assertIn("skipping a cut last line", err)
        q = self.write("t.jsonl", [row(0)], tail='{"run": 1, "sch\n' + json.dumps(row(2)) + "\n")
        with self.assertRaises(results.ResultsError) as e:
            self.read(q)
        self.assertIn("t.jsonl: line 2: expected a JSON result row", str(e.exception))
        for k, bad in enumerate(("[1, 2]\n", '{"run": "1", "scheme": "vmcs"}\n')):  # not a row; a run that is no index
            p = self.write(f"u{k}.jsonl", [row(0)], tail=bad + json.dumps(row(5)) + "\n")
            with self.assertRaises(results.ResultsError):
                self.read(p)

    def test_quiet_says_nothing(self):
        p = self.write("s.jsonl", [row(0), failed(1)], tail="{cut")
        _, err = self.read(p, quiet=True)
        self.assertEqual(err, "")


class WithoutTheExtension(unittest.TestCase):
    def test_the_analysis_modules_do_not_load_the_compiled_extension(self):
        import importlib

        for m in ("results", "stats", "claims", "faults", "report", "calibration", "recording"):
            importlib.import_module(f"vmcs.{m}")
        self.assertNotIn("vmcs._vmcs", sys.modules)  # a notebook with results only needs none of it


class CellTable(_Files):
    """The counts per cell: a safe completion has no collision of any kind; cells in order."""

    def test_counts_per_cell_and_safe_completions(self):
        rows = [row(0, params={"world.map": "../maps/a.bt"}, collisions=0, uv_contacts=0),
                row(1, params={"world.map": "../maps/a.bt"}, collisions=3, uv_contacts=0),  # completed, not safe
                row(2, params={"world.map": "../maps/a.bt"}, collisions=0, uv_contacts=1),  # a contact: not safe
                row(3, params={"world.map": "b.bt"}, completed=False, collisions=0, uv_contacts=0)]
        table = results.cell_table(rows, ["world.map", "scheme"]).splitlines()
        self.assertEqual(len(table), 4)
        self.assertEqual(table[2], "| a.bt | vmcs | 3 | 3 | 1 | 3 (1) | 1 (1) |")
        self.assertEqual(table[3], "| b.bt | vmcs | 1 | 0 | 0 | 0 (0) | 0 (0) |")
        self.assertEqual(results.cell_table([row(0)], ["world.map"]).splitlines()[2],
                         "| (base) | 1 | 1 | 1 | 0 (0) | 0 (0) |")  # not varied: the base scenario's
        self.assertFalse(results.is_safe_completion(rows[1]))
        self.assertTrue(results.is_safe_completion(rows[0]))

    def test_command_line(self):
        p = self.write("a.jsonl", [row(0, collisions=0), row(1, completed=False)])
        out = io.StringIO()
        with contextlib.redirect_stdout(out):
            self.assertEqual(results.main([p, "--by", "scheme"]), 0)
        self.assertIn("| vmcs | 2 | 1 | 1 | 0 (0) | 0 (0) |", out.getvalue())
        err = io.StringIO()
        with contextlib.redirect_stderr(err):
            self.assertEqual(results.main([os.path.join(self.dir, "none.jsonl")]), 2)
        self.assertIn("none.jsonl: no such file", err.getvalue())


if __name__ == "__main__":
    unittest.main(argv=sys.argv[:1], verbosity=1)
