"""scripts/vmcs_soak.py: its arithmetic on known samples, and a short soak end to end (run by CTest).

Usage: PYTHONPATH=scripts /usr/bin/python3 test_soak.py SOURCE_DIR [VMCS_BINARY WORK_DIR]
(CTest sets PYTHONPATH, tests/scripts/CMakeLists.txt.)
"""
import json
import os
import sys
import unittest

SRC = sys.argv[1] if len(sys.argv) > 1 else os.path.join(os.path.dirname(__file__), "..", "..")
VMCS = sys.argv[2] if len(sys.argv) > 2 else None
WORK = sys.argv[3] if len(sys.argv) > 3 else None
import vmcs_soak  # noqa: E402  (scripts/, on PYTHONPATH)


class Summary(unittest.TestCase):
    def test_growth_and_slope_of_a_known_line(self):
        # 50 MB, then 1 MB a minute from t = 60 s: 60 KiB units chosen so MB are exact.
        kib_per_mb = 1e6 / 1024
        samples = [(0.0, 50 * kib_per_mb), (30.0, 55 * kib_per_mb)]
        samples += [(60.0 + 60 * i, (56 + i) * kib_per_mb) for i in range(5)]
        s = vmcs_soak.summary(samples, warm_s=60.0)
        self.assertAlmostEqual(s["rss_start_mb"], 50.0)
        self.assertAlmostEqual(s["rss_warm_mb"], 56.0)
        self.assertAlmostEqual(s["rss_end_mb"], 60.0)
        self.assertAlmostEqual(s["rss_peak_mb"], 60.0)
        self.assertAlmostEqual(s["growth_since_start"], 0.2)
        self.assertAlmostEqual(s["growth_since_warm_up"], 4 / 56)
        self.assertAlmostEqual(s["slope_after_warm_up_mb_per_min"], 1.0)

    def test_flat_and_degenerate_inputs(self):
        s = vmcs_soak.summary([(0.0, 1000), (10.0, 1000), (20.0, 1000)], warm_s=5.0)
        self.assertEqual(s["slope_after_warm_up_mb_per_min"], 0.0)
        self.assertIsNone(vmcs_soak.summary([(0.0, 1000)], warm_s=0.0)["slope_after_warm_up_mb_per_min"])
        with self.assertRaises(ValueError):
            vmcs_soak.summary([], warm_s=0.0)
        with self.assertRaises(ValueError):
            vmcs_soak.summary([(0.0, 1)], warm_s=-1.0)

    def test_the_server_process_is_found_below_a_wrapper(self):
        self.assertEqual(vmcs_soak.server_pid(os.getpid(), name=open(f"/proc/{os.getpid()}/comm").read().strip()),
                         os.getpid())
        self.assertIsNone(vmcs_soak.server_pid(os.getpid(), name="no-such-process-name"))


@unittest.skipUnless(VMCS, "needs the vmcs binary")
class EndToEnd(unittest.TestCase):
    def test_a_short_soak_samples_the_server_and_keeps_the_bench_report(self):
        out = os.path.join(WORK, "soak")
        rc = vmcs_soak.main(["--vmcs", VMCS, "--seconds", "4", "--every", "0.5", "--batch", "0", "--requests", "5",
                             "--map-dir", os.path.join(SRC, "maps"), "-o", out, "--plot"])
        self.assertEqual(rc, 0)
        with open(os.path.join(out, "soak.json")) as f:
            r = json.load(f)
        self.assertGreaterEqual(len(r["soak_samples_s_kib"]), 4)
        self.assertGreater(r["summary"]["rss_start_mb"], 1.0)
        soak = r["bench"]["soak"]
        self.assertEqual(soak["unexpected_status"], 0)
        self.assertEqual(soak["unexpected_5xx"], 0)
        self.assertTrue(soak["missions_accounted_for"])
        self.assertTrue(os.path.getsize(os.path.join(out, "soak-rss.png")) > 1000)
        self.assertEqual(vmcs_soak.main(["--vmcs", "/nonexistent", "-o", out]), 2)


if __name__ == "__main__":
    unittest.main(argv=[sys.argv[0]])
