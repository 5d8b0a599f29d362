"""vmcs.claims, vmcs.results and the report (scripts/plot_results.py over vmcs.report) on
synthetic data folders (run by CTest).

Usage: PYTHONPATH=build/python /usr/bin/python3 test_claims.py SOURCE_DIR
(the package's analysis modules; not its compiled extension: CTest sets PYTHONPATH,
tests/scripts/CMakeLists.txt).
No vmcs binary: the folders are written here with the layout of reproduce.sh (sweep JSON
lines, run folders) and outcomes chosen so that each rule's verdict is known in advance.
"""
import csv
import json
import math
import os
import shutil
import subprocess
import sys
import tempfile
import unittest

import numpy as np

from vmcs import claims as vc
from vmcs import stats as vs

SRC = sys.argv[1] if len(sys.argv) > 1 else os.path.join(os.path.dirname(__file__), "..", "..")

IDS = ["fig9", "fig10a", "fig10b-grows", "fig10b-nonlinear", "fig10b-spread", "fig10c", "fig8",
       "fig11-bounded", "fig11-level", "fig12"]
TIMEOUT = 60.0


def write_sweep(folder, name, key, groups):
    """groups: {(level, scheme): [completion time or None (censored at the timeout)]}."""
    with open(os.path.join(folder, f"{name}.jsonl"), "w") as f:
        seed = 0
        for (level, scheme), times in groups.items():
            for t in times:
                seed += 1
                done = bool(t is not None and t < TIMEOUT)
                f.write(json.dumps({"scheme": scheme, "seed": seed, "params": {key: level},
                                    "targets_empty_time_s": float(t) if done else None,
                                    "sim_time_s": float(t) if done else TIMEOUT, "completed": done,
                                    "num_uvs": level if key == "uvs.count" else 10,
                                    "stalled_uv_steps": 3 * seed}) + "\n")


def times(rng, mean, sd, n=30):
    return list(np.clip(rng.normal(mean, sd, n), 1.0, 100.0))


def write_run(folder, t, k, spawned, per_uv=None, jain=0.98):
    """A robustness run folder: timeseries.csv (K = k), uvs.csv (per_uv: {uv: throughput array})."""
    os.makedirs(folder, exist_ok=True)
    with open(os.path.join(folder, "timeseries.csv"), "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["time_s", "remaining_load", "carried_load", "delivered_load", "spawned_load", "active_targets"])
        for row in zip(t, k, np.zeros_like(t), spawned - k, spawned, np.ones_like(t)):
            w.writerow([f"{x:.6g}" for x in row])
    with open(os.path.join(folder, "uvs.csv"), "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["time_s", "uv", "collected_load", "throughput_ups"])
        ut = np.arange(0.0, t[-1] + 0.5, 1.0)
        for i, tq in enumerate(ut):
            for uv, thr in (per_uv or {}).items():
                w.writerow([f"{tq:g}", uv, f"{thr[i] * tq:.6g}", "" if tq == 0 else f"{thr[i]:.6g}"])
    with open(os.path.join(folder, "summary.json"), "w") as f:
        json.dump({"sim_time_s": float(t[-1]), "total_load": float(spawned[-1]), "delivered_load": float(spawned[-1] - k[-1]),
                   "jain_fairness": jain, "num_uvs": len(per_uv or {})}, f)


def converging_throughput(n_uv, t_end, rng):
    ut = np.arange(0.0, t_end + 0.5, 1.0)
    a = rng.uniform(-0.6, 0.6, n_uv)
    return {uv: 30.0 * (1 + a[uv] * np.exp(-ut / (0.1 * t_end))) for uv in range(n_uv)}


def paper_like(folder):
    """Every claim of the paper holds, clearly."""
    rng = np.random.default_rng(100)
    g9 = {}
    for n in (10, 20, 30, 40, 50):
        g9[(n, "vmcs")] = times(rng, 20, 3)
        g9[(n, "centralized")] = times(rng, 50, 8)  # some beyond 60 s: censored
    write_sweep(folder, "fig9", "uvs.count", g9)
    write_sweep(folder, "fig10a", "network.range_m",
                {(20, "vmcs"): times(rng, 32, 4), (30, "vmcs"): times(rng, 15, 2), (40, "vmcs"): times(rng, 30, 4)})
    write_sweep(folder, "fig10b", "mission.targets",
                {(10, "vmcs"): times(rng, 15, 0.5), (20, "vmcs"): times(rng, 30, 4), (40, "vmcs"): times(rng, 40, 5)})
    write_sweep(folder, "fig10c", "uvs.count",
                {(5, "vmcs"): times(rng, 50, 3), (10, "vmcs"): times(rng, 35, 3), (20, "vmcs"): times(rng, 25, 3),
                 (40, "vmcs"): times(rng, 15, 2)})
    with open(os.path.join(folder, "fig8.jsonl"), "w") as f:
        for i, m in enumerate(rng.normal(9.2, 0.3, 30)):
            f.write(json.dumps({"scheme": "vmcs", "seed": i, "params": {}, "min_uv_distance_after_spawn_m": float(m)}) + "\n")
        f.write(json.dumps({"scheme": "vmcs", "seed": 99, "params": {}, "min_uv_distance_after_spawn_m": None}) + "\n")
    t = np.arange(0.0, 600.0, 0.5)
    for seed in (1, 2, 3):
        k = 700 + 80 * np.sin(t / 15.0 + seed) + rng.normal(0, 10, t.size)
        write_run(os.path.join(folder, "fig11", f"seed-{seed}"), t, k, 600.0 * t,
                  converging_throughput(20, t[-1], rng))
    fig8 = os.path.join(folder, "fig8")
    os.makedirs(fig8)
    with open(os.path.join(fig8, "uvs.csv"), "w") as f:
        f.write("time_s,uv,nearest_uv_m\n")
        for tq in np.arange(0, 30, 0.5):
            for uv in range(4):
                f.write(f"{tq:g},{uv},{9 + np.sin(tq + uv):.4f}\n")
    with open(os.path.join(fig8, "summary.json"), "w") as f:
        json.dump({"seed": 1, "num_uvs": 4, "num_targets": 5}, f)


def contradicting(folder):
    """The claims fail or cannot be tested, each in a known way."""
    rng = np.random.default_rng(200)
    g9 = {}
    for n in (10, 20, 30, 40, 50):
        g9[(n, "vmcs")] = times(rng, 20, 3) if n != 30 else times(rng, 45, 3)
        g9[(n, "centralized")] = times(rng, 35, 3)
    write_sweep(folder, "fig9", "uvs.count", g9)
    write_sweep(folder, "fig10a", "network.range_m",
                {(20, "vmcs"): times(rng, 32, 4), (30, "vmcs"): times(rng, 30, 4), (40, "vmcs"): times(rng, 15, 2)})
    write_sweep(folder, "fig10b", "mission.targets",
                {(10, "vmcs"): times(rng, 15, 2), (20, "vmcs"): [None] * 30, (40, "vmcs"): [None] * 30})
    write_sweep(folder, "fig10c", "uvs.count", {(n, "vmcs"): [None] * 10 for n in (5, 10, 20)})
    with open(os.path.join(folder, "fig8.jsonl"), "w") as f:
        for i, m in enumerate(rng.normal(5.0, 0.5, 20)):
            f.write(json.dumps({"min_uv_distance_after_spawn_m": float(m)}) + "\n")
    t = np.arange(0.0, 300.0, 0.5)
    write_run(os.path.join(folder, "fig11"), t, 300.0 * t, 600.0 * t, {uv: np.zeros(301) for uv in range(5)})


def read(path):
    with open(path) as f:
        return f.read()


def read_jsonl(path):
    return [json.loads(line) for line in read(path).splitlines() if line.strip()]


def by_id(result):
    return {c["id"]: c for c in result}


class Shape(unittest.TestCase):
    def test_empty_folder(self):
        with tempfile.TemporaryDirectory() as d:
            res = vc.evaluate(d, n_boot=50)
            self.assertEqual([c["id"] for c in res], IDS)
            for c in res:
                self.assertEqual(c["verdict"], "untestable", c["id"])
                self.assertTrue(c["reason"].startswith("no data"), c)
                self.assertEqual(c["score"], 0.0)
                self.assertEqual(set(c) >= {"id", "claim", "verdict", "reason", "statistic", "score", "table"}, True)
            self.assertEqual(vc.completion_rate(d), 0.0)


class FailedRuns(unittest.TestCase):
    """Rows of runs that failed (vmcs sweep keeps going and writes their error) are no samples."""

    def test_failed_rows_are_left_out_and_a_retried_run_counts_once(self):
        with tempfile.TemporaryDirectory() as d:
            p = os.path.join(d, "s.jsonl")
            ok = {"experiment": "s", "experiment_fingerprint": "f", "scheme": "vmcs", "seed": 1, "params": {},
                  "completed": True, "targets_empty_time_s": 5.0, "sim_time_s": 5.0}
            with open(p, "w") as f:
                f.write(json.dumps(dict(ok, run=0)) + "\n")
                f.write(json.dumps({"experiment": "s", "experiment_fingerprint": "f", "run": 1, "scheme": "vmcs",
                                    "seed": 2, "params": {}, "failed": True, "completed": False,
                                    "end_reason": "failed", "error": "maps/x.bt: cannot open"}) + "\n")
                f.write(json.dumps({"experiment": "s", "experiment_fingerprint": "f", "run": 2, "scheme": "vmcs",
                                    "seed": 3, "params": {}, "failed": True, "completed": False,
                                    "end_reason": "failed", "error": "gone"}) + "\n")
                f.write(json.dumps(dict(ok, run=2, seed=3)) + "\n")  # run 2 again, after --resume
            rows = vc.load_jsonl(p)
            self.assertEqual([r["run"] for r in rows], [0, 2])
            self.assertTrue(all(not r.get("failed") for r in rows))


class _Folder(unittest.TestCase):
    """A synthetic data folder written once per class by MAKE, evaluated with N_BOOT replicates."""
    MAKE, N_BOOT = None, 500

    @classmethod
    def setUpClass(cls):
        cls.dir = tempfile.mkdtemp()
        cls.MAKE(cls.dir)
        cls.res = by_id(vc.evaluate(cls.dir, n_boot=cls.N_BOOT, seed=3))

    @classmethod
    def tearDownClass(cls):
        shutil.rmtree(cls.dir)


class PaperLike(_Folder):
    MAKE = staticmethod(paper_like)

    def test_every_claim_holds(self):
        for cid in IDS:
            c = self.res[cid]
            self.assertEqual(c["verdict"], "holds", f"{cid}: {c['reason']} / {c['statistic']}")
            self.assertEqual(c["reason"], "")
            self.assertTrue(c["statistic"])
            self.assertGreater(c["score"], 0.9, cid)
            self.assertLessEqual(c["score"], 1.0, cid)

    def test_fig9_table_matches_the_estimators(self):
        c = self.res["fig9"]
        self.assertEqual(len(c["table"]), 10)
        rows = read_jsonl(os.path.join(self.dir, "fig9.jsonl"))
        for r in c["table"]:
            sel = [x for x in rows if x["params"]["uvs.count"] == r["level"] and x["scheme"] == r["scheme"]]
            t = [x["targets_empty_time_s"] if x["targets_empty_time_s"] is not None else x["sim_time_s"] for x in sel]
            e = [x["targets_empty_time_s"] is not None for x in sel]
            self.assertEqual(r["runs"], 30)
            self.assertEqual(r["completed"], sum(e))
            self.assertAlmostEqual(r["rmst"], vs.rmst(t, e, TIMEOUT)[0], places=12)  # tau = the 60 s timeout
            self.assertEqual(r["km_median"], vs.median(t, e)[0])
            self.assertAlmostEqual(r["stalled_uv_steps"], np.mean([x["stalled_uv_steps"] for x in sel]))
        self.assertEqual(len(c["comparisons"]), 5)
        for comp in c["comparisons"]:
            self.assertGreater(comp["effect_lo"], 0)  # centralized slower by a clear margin
            self.assertLess(comp["logrank_p"], 0.05)

    def test_fig10b_statistics(self):
        t = self.res["fig10b-grows"]
        self.assertGreater(t["score"], 0.99)
        self.assertLess(t["cox"]["coef"], 0)  # time grows with |M|: the completion hazard falls
        self.assertGreater(self.res["fig10c"]["cox"]["coef"], 0)  # more UVs: completes sooner
        c, lo, hi = self.res["fig10b-nonlinear"]["curvature"]
        rm = [r["rmst"] for r in self.res["fig10b-nonlinear"]["table"]]
        self.assertAlmostEqual(c, (rm[2] - rm[1]) - 2 * (rm[1] - rm[0]), places=9)
        self.assertLess(hi, 0)
        self.assertLess(lo, c)

    def test_fig11_fig12_tables(self):
        b = self.res["fig11-bounded"]
        self.assertEqual([r["seed"] for r in b["table"]], ["1", "2", "3"])
        self.assertAlmostEqual(b["arrival_rate"], 600.0, delta=2.0)
        self.assertIn("mean over 3 seeds", b["statistic"])
        self.assertAlmostEqual(self.res["fig11-level"]["median_K"], 700, delta=30)
        for r in self.res["fig12"]["table"]:
            self.assertLess(r["cv_last"], 0.01)
            self.assertGreater(r["cv_early"], 0.05)
            self.assertEqual(r["jain"], 0.98)
        h = vc.second_half_K(os.path.join(self.dir, "fig11", "seed-1"))
        self.assertGreaterEqual(h["time_s"][0], h["t_end"] / 2)
        self.assertAlmostEqual(h["mean_K"], float(np.mean(h["K"])))

    def test_fig8_fractions(self):
        row = self.res["fig8"]["table"][0]
        self.assertEqual(row["runs"], 30)  # the null minimum (one UV) is left out
        self.assertEqual(row["above_7_5"], 30)
        self.assertEqual(self.res["fig8"]["score"], 1.0)

    def test_deterministic(self):
        again = by_id(vc.evaluate(self.dir, n_boot=500, seed=3))
        self.assertEqual(again["fig10b-nonlinear"]["curvature"], self.res["fig10b-nonlinear"]["curvature"])
        self.assertEqual([again[i]["statistic"] for i in IDS], [self.res[i]["statistic"] for i in IDS])
        other = by_id(vc.evaluate(self.dir, n_boot=500, seed=4))
        self.assertNotEqual(other["fig10b-nonlinear"]["curvature"][1:], self.res["fig10b-nonlinear"]["curvature"][1:])

    def test_completion_rate(self):
        # VMCS runs of fig9 and fig10a-c that completed before 60 s, counted directly
        done = runs = 0
        for name in ("fig9", "fig10a", "fig10b", "fig10c"):
            for r in read_jsonl(os.path.join(self.dir, f"{name}.jsonl")):
                if r["scheme"] == "vmcs":
                    runs += 1
                    done += r["targets_empty_time_s"] is not None
        self.assertAlmostEqual(vc.completion_rate(self.dir), done / runs)


class Contradicting(_Folder):
    MAKE, N_BOOT = staticmethod(contradicting), 300

    def verdict(self, cid, verdict, reason_has=None):
        c = self.res[cid]
        self.assertEqual(c["verdict"], verdict, f"{cid}: {c['reason']} / {c['statistic']}")
        self.assertTrue(c["reason"], cid)
        if reason_has:
            self.assertIn(reason_has, c["reason"], cid)
        self.assertGreaterEqual(c["score"], 0.0)
        self.assertLessEqual(c["score"], 1.0)
        return c

    def test_fig9_names_the_failing_size(self):
        c = self.verdict("fig9", "does not hold", "|N| = 30")
        self.assertNotIn("10", c["reason"])
        self.assertAlmostEqual(c["score"], 0.8)  # 4 of 5 sizes with the lower RMST

    def test_fig10a_wrong_best(self):
        c = self.verdict("fig10a", "does not hold", "40 m")
        self.assertEqual(c["score"], 0.0)

    def test_fig10b_untestable_pairs(self):
        c = self.verdict("fig10b-grows", "untestable", "|M| = 20 and 40")
        self.assertAlmostEqual(c["score"], 0.5)  # 10 -> 20 ordered, 20 -> 40 tied at the timeout
        self.verdict("fig10b-nonlinear", "untestable", "|M| = 20: 0/30")
        self.assertEqual(self.res["fig10b-nonlinear"]["score"], 0.0)
        self.verdict("fig10b-spread", "untestable", "fewer than 5")

    def test_fig10c_none_completed(self):
        c = self.verdict("fig10c", "untestable")
        self.assertEqual(c["score"], 0.0)
        self.assertIsNone(c["cox"]["coef"])

    def test_fig8_too_close(self):
        c = self.verdict("fig8", "does not hold", "7.5 m")
        self.assertAlmostEqual(c["score"], c["table"][0]["median"] / 8.5)

    def test_fig11_linear_growth(self):
        b = self.verdict("fig11-bounded", "does not hold")
        self.assertIn("one seed", b["statistic"])  # fig11/ holding a run directly: one seed
        self.assertAlmostEqual(b["slope"][0], 300.0, places=6)
        self.assertAlmostEqual(b["score"], 0.5, places=3)  # 1 - 300 / 600
        lv = self.verdict("fig11-level", "does not hold", "outside")
        self.assertAlmostEqual(lv["score"], math.exp(-abs(math.log(lv["median_K"] / 700))))

    def test_fig12_nothing_collected(self):
        c = self.verdict("fig12", "untestable", "no UV collected")
        self.assertEqual(c["score"], 0.0)


class Robustness(unittest.TestCase):
    """Found in review: a significant log-rank the other way, and data an interrupted run leaves."""

    def setUp(self):
        self.dir = tempfile.mkdtemp(prefix="vmcs_claims_rob_")

    def tearDown(self):
        shutil.rmtree(self.dir, ignore_errors=True)

    def test_logrank_significant_the_wrong_way_does_not_count(self):
        # VMCS: all 30 done at 10 s. Centralized: 25 done at 1 s, 5 censored at 60 s. RMST
        # favours VMCS by a hair (0.83 s) but the log-rank p (~7e-5) says centralized
        # completes sooner: VMCS does not "beat" it.
        g = {}
        for n in (10, 20):
            g[(n, "vmcs")] = [10.0] * 30
            g[(n, "centralized")] = [1.0] * 25 + [None] * 5
        write_sweep(self.dir, "fig9", "uvs.count", g)
        res = {c["id"]: c for c in vc.evaluate(self.dir, n_boot=50)}
        self.assertEqual(res["fig9"]["verdict"], "does not hold", res["fig9"]["statistic"])
        (ta, ea), (tb, eb) = vc.sweep_summary(self.dir, "fig9")["groups"][(10, "vmcs")], \
            vc.sweep_summary(self.dir, "fig9")["groups"][(10, "centralized")]
        self.assertLess(vs.logrank_oe(ta, ea, tb, eb), 0.0)  # VMCS has fewer events than expected
        self.assertLess(vs.logrank(ta, ea, tb, eb)[1], 0.001)

    def test_levels_of_other_schemes_are_not_mixed(self):
        # No VMCS rows: the first scheme's levels only (scheme "b" at 20 m is left out).
        write_sweep(self.dir, "fig10a", "network.range_m", {(30, "a"): [10.0] * 15, (20, "b"): [30.0] * 15,
                                                            (40, "a"): [20.0] * 15})
        res = {c["id"]: c for c in vc.evaluate(self.dir, n_boot=50)}
        self.assertEqual(res["fig10a"]["verdict"], "holds", res["fig10a"]["statistic"])
        self.assertEqual([r["scheme"] for r in res["fig10a"]["table"]], ["a", "a"])

    def test_cut_last_line_and_null_times_are_read(self):
        write_sweep(self.dir, "fig10a", "network.range_m", {(20, "vmcs"): [30.0] * 15, (30, "vmcs"): [10.0] * 15,
                                                            (40, "vmcs"): [20.0] * 15})
        with open(os.path.join(self.dir, "fig10a.jsonl"), "a") as f:
            f.write(json.dumps({"scheme": "vmcs", "seed": 99, "params": {"network.range_m": 30},
                                "targets_empty_time_s": None, "sim_time_s": None}) + "\n")
            f.write('{"scheme": "vmcs", "seed": 100, "par')  # cut by an interruption
        rows = vc.load_jsonl(os.path.join(self.dir, "fig10a.jsonl"))
        self.assertEqual(len(rows), 46)
        self.assertEqual(vc.survival_of(rows[-1]), (60.0, False))  # null censor time: the 60 s timeout
        res = {c["id"]: c for c in vc.evaluate(self.dir, n_boot=50)}
        self.assertEqual(res["fig10a"]["verdict"], "holds", res["fig10a"]["statistic"])


class Report(unittest.TestCase):
    def test_plot_results_end_to_end(self):
        with tempfile.TemporaryDirectory() as d:
            data, out = os.path.join(d, "data"), os.path.join(d, "out")
            os.makedirs(os.path.join(data, "previous"))
            paper_like(data)
            contradicting(os.path.join(data, "previous"))
            r = subprocess.run([sys.executable, os.path.join(SRC, "scripts", "plot_results.py"), "--data", data,
                                "--out", out, "--wall-s", "12", "--title-note", "Synthetic data.", "--n-boot", "200"],
                               capture_output=True, text=True)
            self.assertEqual(r.returncode, 0, r.stderr)
            for name in ("fig8", "fig9", "fig10a", "fig10b", "fig10c", "fig11", "fig12"):
                self.assertGreater(os.path.getsize(os.path.join(out, "results", f"{name}.png")), 10000, name)
            md = read(os.path.join(out, "results.md"))
            self.assertIn("Synthetic data.", md)
            self.assertIn("previous parameter set", md)
            summary = md.split("## Fig. 9")[0]
            for cid in IDS:
                self.assertIn(f"`{cid}`", summary)
            self.assertEqual(summary.count("| **holds** |"), len(IDS))  # current: all hold; previous: none
            self.assertIn("**does not hold** (not shorter with p < 0.05 at |N| = 30)", md)
            self.assertIn("\\|N\\|", md)  # pipes escaped inside tables
            self.assertNotIn("cluttered", md.lower().split("## fig. 12")[1])  # no cluttered data: no section


class CorpusSection(unittest.TestCase):
    """vmcs.report.corpus_section on rows whose statistics are known."""

    def test_the_table_counts_what_the_rows_hold_and_the_criterion_names_a_collision(self):
        import vmcs.report as vr
        rows = []
        for k in range(10):  # corridor vmcs: 4 completed (one with a UV-UV contact), no collision
            rows.append({"run": k, "scheme": "vmcs", "params": {"world.map": "/x/corridor.bt"},
                         "completed": k < 4, "completion_time_s": 10.0 + k if k < 4 else None, "sim_time_s": 60.0,
                         "collisions": 0, "uv_contacts": 1 if k == 0 else 0})
        for k in range(10, 20):  # pillars vmcs: none completed, one run with 3 collisions
            rows.append({"run": k, "scheme": "vmcs", "params": {"world.map": "/x/pillars.bt"}, "completed": False,
                         "completion_time_s": None, "sim_time_s": 60.0, "collisions": 3 if k == 10 else 0,
                         "uv_contacts": 2})
        with tempfile.TemporaryDirectory() as d:
            with open(os.path.join(d, "corpus.jsonl"), "w") as f:
                f.write("".join(json.dumps(r) + "\n" for r in rows))
            md = "\n".join(vr.corpus_section(d, d))
            self.assertGreater(os.path.getsize(os.path.join(d, "corpus.png")), 5000)
        corridor = [line for line in md.splitlines() if line.startswith("| corridor.bt | vmcs |")][0]
        self.assertIn("| 10 | 4 (17-69 %) |", corridor)  # Wilson 95 % of 4/10
        self.assertIn("| 0 (0) | 0.1 (1) | 3 |", corridor)  # safe completions: 4 less the one with a contact
        pillars = [line for line in md.splitlines() if line.startswith("| pillars.bt | vmcs |")][0]
        self.assertIn("| 60.0 [60.0, 60.0] | 3 (1) | 2.0 (10) | 0 |", pillars)
        self.assertIn("does not hold: pillars.bt vmcs: 3 in 10 runs.", md)
        self.assertEqual(vr.corpus_section(os.path.join(d, "none"), d), [])


if __name__ == "__main__":
    unittest.main(argv=[sys.argv[0]], verbosity=1)
