"""The map corpus (vmcs.corpus) fitted and run from the map alone (run by CTest).

Every corpus map is made from its cloud with `vmcs map convert` (the maps users bring: a
narrow corridor, a points-only pillar hall, one lidar scan, a three-room apartment scanned
room by room, a campus-size outdoor map), then `vmcs run --map M` runs each runnable one, the
shipped maps and ../shared's real map with no other input, for every VMCS scheme (seed 1; vmcs
also seed 2; the campus, whose world takes about 1 GB and several seconds to load, with vmcs
seed 1 only): exit 0 and no UV-obstacle collision, and `vmcs scenario --map M` prints exactly
the scenario.yaml the run wrote. The
single scan (free only along its rays) is refused in one line that says what would work.
UV-UV contacts are printed, not asserted (docs/results.md has them over 30 seeds).

Usage: PYTHONPATH=python /usr/bin/python3 test_corpus.py SOURCE_DIR VMCS_BINARY WORK_DIR
"""
import json
import os
import shutil
import subprocess
import sys
import unittest

SRC, VMCS, WORK = sys.argv[1:4]
import vmcs.corpus  # noqa: E402  (the package's pure-Python part, on PYTHONPATH)

SCHEMES = ["vmcs", "vmcs-commit", "vmcs-geodesic", "vmcs-yield", "vmcs-geodesic-yield"]
SEEDS = [1, 2]


def vmcs_cli(*args):
    return subprocess.run([VMCS, *[str(a) for a in args]], capture_output=True, text=True)


class Corpus(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        shutil.rmtree(WORK, ignore_errors=True)
        cls.maps = vmcs.corpus.build(os.path.join(WORK, "maps"), VMCS)
        cls.runnable = [cls.maps["corridor"], cls.maps["pillars"], cls.maps["apartment"]]
        cls.runnable += [os.path.join(SRC, "maps", m + ".bt") for m in ("forest", "urban", "boxes")]
        real = os.path.join(SRC, "..", "shared", "maps", "ecmrv4_withfree.ot")
        if os.path.exists(real):
            cls.runnable.append(real)

    def test_the_corpus_is_what_it_claims(self):
        info = {n: json.loads(vmcs_cli("map", "info", "--json", p).stdout) for n, p in self.maps.items()}
        self.assertLess(info["corridor"]["bounds_min_m"][0], 0)  # negative coordinates
        self.assertAlmostEqual(info["corridor"]["resolution_m"], 0.08)
        self.assertEqual(info["pillars"]["free_volume_m3"], 0.0)  # points only: nothing observed free
        for name in ("pillars", "scan"):
            i = info[name]
            box = i["occupied_volume_m3"] + i["free_volume_m3"] + i["unknown_volume_m3"]
            self.assertGreater(i["unknown_volume_m3"] / box, 0.85, name)
        self.assertGreater(info["apartment"]["free_volume_m3"], 100.0)
        campus = info["campus"]  # campus-size: about 300 x 170 x 26 m at 0.2 m, points only
        self.assertAlmostEqual(campus["resolution_m"], 0.2)
        size = [hi - lo for lo, hi in zip(campus["bounds_min_m"], campus["bounds_max_m"])]
        for got, want in zip(size, (292.0, 168.0, 26.0)):
            self.assertAlmostEqual(got, want, delta=3.0)
        self.assertEqual(campus["free_volume_m3"], 0.0)

    def test_every_runnable_map_runs_from_the_map_alone_without_obstacle_collisions(self):
        for m in self.runnable + [self.maps["campus"]]:
            big = m == self.maps["campus"]
            for scheme in SCHEMES[:1] if big else SCHEMES:
                for seed in SEEDS[:1] if big or scheme != "vmcs" else SEEDS:
                    out = os.path.join(WORK, "run")
                    r = vmcs_cli("run", "--map", m, "--scheme", scheme, "--seed", seed, "-q", "-o", out)
                    self.assertEqual(r.returncode, 0, f"{m} {scheme} seed {seed}: {r.stderr}")
                    with open(os.path.join(out, "summary.json")) as f:
                        s = json.load(f)
                    print(f"{os.path.basename(m)} {scheme} seed {seed}: {s['collisions']} UV-obstacle collisions, "
                          f"{s['uv_contacts']} UV-UV contacts, completed {s['completed']}")
                    self.assertEqual(s["collisions"], 0, f"{m} {scheme} seed {seed}")
                    if scheme == "vmcs":  # what ran is what `vmcs scenario --map` prints
                        printed = vmcs_cli("scenario", "--map", m, "--seed", seed)
                        self.assertEqual(printed.returncode, 0, printed.stderr)
                        with open(os.path.join(out, "scenario.yaml")) as f:
                            self.assertEqual(printed.stdout, f.read(), f"{m} seed {seed}")

    def test_a_points_only_cloud_flies_its_unknown_space_as_free_and_says_so(self):
        r = vmcs_cli("scenario", "--map", self.maps["pillars"])
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertIn("#   world.unknown: free (default occupied; no cell of the map is observed free", r.stdout)
        chosen = vmcs_cli("run", "--map", self.maps["pillars"], "--unknown", "occupied", "-q")
        self.assertEqual(chosen.returncode, 2)
        self.assertIn("no free space for a UV", chosen.stderr)

    def test_a_single_scan_is_refused_in_one_line_saying_what_would_work(self):
        out = os.path.join(WORK, "scan-run")
        r = vmcs_cli("run", "--map", self.maps["scan"], "-q", "-o", out)
        self.assertEqual(r.returncode, 2, r.stderr)
        self.assertEqual(r.stderr.count("\n"), 1, r.stderr)
        self.assertIn("no usable free space", r.stderr)
        self.assertIn("--unknown free", r.stderr)
        self.assertFalse(os.path.exists(out))


if __name__ == "__main__":
    unittest.main(argv=sys.argv[:1], verbosity=2)
