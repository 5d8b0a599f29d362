"""vmcs render / vmcs replay / the Python recording reader, end to end (run by CTest).

Usage: PYTHONPATH=build/python python3 test_render.py VMCS_EXE SOURCE_DIR SCRATCH_DIR
Needs Debian's python3-matplotlib and ffmpeg (ffprobe), and the vmcs package on PYTHONPATH
for the reader (vmcs.recording; CTest sets it, tests/apps/CMakeLists.txt).
"""

import csv
import json
import os
import shutil
import subprocess
import sys
import unittest

import matplotlib

matplotlib.use("Agg")
import matplotlib.image as mpimg  # noqa: E402
import numpy as np  # noqa: E402

from vmcs import recording as vr  # noqa: E402

VMCS, SRC, SCRATCH = sys.argv[1:4]

NO_REPLAY = os.environ.get("VMCS_TEST_NO_REPLAY") == "1"  # configured with -DVMCS_BUILD_REPLAY=OFF

RUN = os.path.join(SCRATCH, "forest-run")
OPEN = os.path.join(SCRATCH, "open-run")
SENSED = os.path.join(SCRATCH, "sensed-run")


def vmcs(*args):
    return subprocess.run([VMCS, *args], capture_output=True, text=True)


def rgb(path):
    img = mpimg.imread(path)
    if img.dtype != np.uint8:
        img = (img * 255).round().astype(np.int32)
    return img[..., :3].astype(np.int32)


def near(img, colour, tol=40):
    c = np.array([int(colour[i:i + 2], 16) for i in (1, 3, 5)])
    return np.abs(img - c).sum(axis=2) < tol


def setUpModule():
    shutil.rmtree(SCRATCH, ignore_errors=True)
    os.makedirs(SCRATCH)
    r = vmcs("run", os.path.join(SRC, "maps", "forest.yaml"), "--seed", "3", "--duration", "20", "--record", "-q", "-o", RUN)
    assert r.returncode == 0, r.stderr
    # The previous parameter set (C_max 100): UVs fill up and fly home, so full (red) UVs
    # and a mission longer than 15 s are there to draw.
    r = vmcs("run", os.path.join(SRC, "docs", "scenarios", "previous-defaults.yaml"), "--seed", "5", "--record",
             "--record-rate", "20", "-q", "-o", OPEN)
    assert r.returncode == 0, r.stderr
    # The OMPL scheme planning on the station's sensed map: the recording holds that map.
    scen = os.path.join(SCRATCH, "sensed.yaml")
    with open(scen, "w") as f:
        f.write("scheme: centralized-ompl\nworld: {map: %s, sensing_map: true}\nroutes: {map: sensed}\n"
                "uvs: {count: 4}\ntime: {timeout_s: 8}\n" % os.path.abspath(os.path.join(SRC, "maps", "forest.bt")))
    r = vmcs("run", scen, "--record", "-q", "-o", SENSED)
    assert r.returncode == 0, r.stderr


class Reader(unittest.TestCase):
    def test_matches_uvs_csv(self):
        rec = vr.load(OPEN)
        self.assertEqual(rec.header["frame_interval_s"], 0.05)
        rows = list(csv.DictReader(open(os.path.join(OPEN, "uvs.csv"))))
        by_time = {}
        for row in rows:
            by_time.setdefault(round(float(row["time_s"]), 6), []).append(row)
        matched = 0
        for f, t in enumerate(rec.times[:-1]):
            key = round(float(t), 6)
            if key not in by_time:
                continue
            for row in by_time[key]:
                i = int(row["uv"])
                p = [float(row["x_m"]), float(row["y_m"]), float(row["z_m"])]
                np.testing.assert_allclose(rec.uv_pos[f, i], p, atol=1e-4)
                self.assertAlmostEqual(rec.uv_load[f, i], float(row["load"]), places=3)
                self.assertEqual(rec.true_hops[f, i], int(row["true_hops"]))
                self.assertEqual(rec.believed_hops[f, i], int(row["believed_hops"]))
                hops = [vr.GATEWAY if h == "g" else int(h) for h in row["next_hops"].split(";") if h]
                self.assertEqual([h for h in rec.next_hops[f, i] if h != vr.NO_HOP], hops)
            matched += 1
        # uvs.csv is sampled every 0.1 s, the recording at 20 Hz: every CSV time is a frame.
        self.assertEqual(matched, len(by_time))

    def test_targets_match_targets_csv(self):
        rec = vr.load(OPEN)
        rows = list(csv.DictReader(open(os.path.join(OPEN, "targets.csv"))))
        self.assertEqual(rec.num_targets, len(rows))
        final = rec.target_remaining(rec.num_frames - 1)
        for row in rows:
            k = int(row["target"])
            np.testing.assert_allclose(rec.target_pos[k], [float(row["x_m"]), float(row["y_m"]), float(row["z_m"])], atol=1e-4)
            self.assertAlmostEqual(rec.target_initial[k], float(row["initial_load"]), places=2)
            self.assertAlmostEqual(final[k], float(row["remaining_load"]), places=2)
        # Remaining load never grows, and before the spawn time no target exists.
        k_t = [np.nansum(rec.target_remaining(f)) for f in range(rec.num_frames)]
        spawned = rec.target_spawn_frame.min()
        self.assertTrue(np.all(np.diff(k_t[spawned:]) <= 1e-3))
        self.assertTrue(np.all(np.isnan(rec.target_remaining(spawned - 1))))

    def test_obstacles_are_the_forest_surface(self):
        rec = vr.load(RUN)
        self.assertGreater(rec.voxel_cells.shape[0], 10000)
        c = rec.voxel_centres()
        self.assertTrue(np.all(c >= rec.world_min) and np.all(c <= rec.world_max))
        self.assertEqual(rec.voxel_size, 0.5)

    def test_sensed_map_cells_are_true_obstacles_learnt_over_time(self):
        rec = vr.load(SENSED)
        self.assertEqual(rec.sensed_time.size, rec.header["sensed"]["count"])
        self.assertGreater(rec.sensed_time.size, 50)
        self.assertEqual(rec.sensed_size, 0.5)
        # Every cell the station holds occupied is an obstacle cell of the world (its surface or
        # inside it: the recorded voxels are the surface, so compare with the cell grid).
        cells = np.floor((rec.sensed_centres - rec.voxel_origin) / rec.voxel_size).astype(np.int64)
        surface = {tuple(c) for c in rec.voxel_cells}
        self.assertGreater(np.mean([tuple(c) in surface for c in cells]), 0.95)
        self.assertTrue(np.all(rec.sensed_time >= 0) and np.all(rec.sensed_time <= rec.times[-1] + 1e-6))
        self.assertLess(np.min(rec.sensed_time), np.max(rec.sensed_time))  # learnt over the run
        self.assertIsNone(vr.load(RUN).header.get("sensed"))
        self.assertEqual(vr.load(RUN).sensed_time.size, 0)

    def test_corrupt_file_is_named(self):
        bad = os.path.join(SCRATCH, "corrupt")
        shutil.copytree(OPEN, bad)
        with open(os.path.join(bad, "recording.bin"), "r+b") as f:
            f.truncate(os.path.getsize(os.path.join(bad, "recording.bin")) - 3)
        with self.assertRaises(vr.RecordingError) as e:
            vr.load(bad)
        self.assertIn("recording.bin", str(e.exception))


class Stills(unittest.TestCase):
    def check_image(self, path, run, min_share):
        img = rgb(path)
        self.assertEqual(img.shape[:2], (900, 1200))
        bg = np.all(img >= 245, axis=2)
        share = 1 - bg.mean()
        self.assertGreater(share, min_share, f"{path}: only {share:.1%} non-background pixels")
        return img

    def render(self, run, view, name, *extra):
        out = os.path.join(SCRATCH, name)
        r = vmcs("render", run, "--view", view, "-o", out, "--width", "1200", "--height", "900", "--dpi", "120", *extra)
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertIn(out, r.stdout)
        return out

    def test_forest_3d_and_top(self):
        rec = vr.load(RUN)
        f = rec.frame_at(12.0)
        frac = np.clip(rec.uv_load[f] / rec.capacity, 0, 1)
        for view in ("3d", "top"):
            img = self.check_image(self.render(RUN, view, f"forest-{view}.png", "--time", "12"), RUN, 0.10)
            # Obstacles are drawn in the height colour map (yellow-orange-brown: r > g > b).
            orange = (img[..., 0] > img[..., 1] + 30) & (img[..., 1] > img[..., 2] + 30)
            self.assertGreater(orange.mean(), 0.01, view)
            # Empty UVs are blue (#1f4fd1): their markers are on the picture.
            if np.any(frac < 0.05):
                self.assertGreater(near(img, "#1f4fd1", 60).sum(), 20, view)

    def test_open_space_top_shows_load_colours_and_links(self):
        rec = vr.load(OPEN)
        # A time when some UV carries a full load: red markers must appear.
        full = np.where((rec.uv_load >= 0.95 * rec.capacity).any(axis=1))[0]
        self.assertGreater(full.size, 0)
        t = rec.times[full[0]]
        img = self.check_image(self.render(OPEN, "top", "open-top.png", "--time", "%.3f" % t), OPEN, 0.03)
        self.assertGreater(near(img, "#d62020", 60).sum(), 20)
        # Links are dark grey lines.
        self.assertGreater(near(img, "#444444", 50).sum(), 50)

    def test_the_sensed_map_is_drawn_unless_left_out(self):
        for view in ("top", "3d"):
            drawn = rgb(self.render(SENSED, view, f"sensed-{view}.png"))
            left = rgb(self.render(SENSED, view, f"sensed-{view}-off.png", "--no-sensed"))
            cyan = near(drawn, "#0aa5c0", 60).sum()
            self.assertGreater(cyan, 30, view)
            self.assertLess(near(left, "#0aa5c0", 60).sum(), 0.2 * cyan, view)

    def test_planned_routes_are_drawn_unless_left_out(self):
        # centralized-ompl (the sensed run): its plans are recorded; a vmcs run has none.
        rec = vr.load(SENSED)
        self.assertGreater(len(rec.routes), 0)
        self.assertEqual(rec.header["routes"]["count"], len(rec.routes))
        self.assertEqual(vr.load(RUN).routes, [])
        self.assertTrue(all(rec.routes[k][0] <= rec.routes[k + 1][0] for k in range(len(rec.routes) - 1)))
        for t, uv, reason, w in rec.routes:
            self.assertIn(reason, ("new goal", "blocked", "retry", "stopped by its sensor"))
            if len(w):  # a route starts where its UV was when it was planned (frames are 0.1 s apart)
                self.assertLess(np.linalg.norm(w[0] - rec.uv_pos[rec.frame_at(t), uv]), 2.0, (t, uv))
        for view in ("top", "3d"):
            drawn = rgb(self.render(SENSED, view, f"routes-{view}.png"))
            left = rgb(self.render(SENSED, view, f"routes-{view}-off.png", "--no-routes"))
            self.assertGreater(np.mean(np.any(drawn != left, axis=2)), 0.001, view)

    def test_a_different_time_gives_a_different_picture(self):
        a = rgb(self.render(OPEN, "3d", "open-a.png", "--time", "3"))
        b = rgb(self.render(OPEN, "3d", "open-b.png", "--time", "15"))
        self.assertGreater(np.mean(np.any(a != b, axis=2)), 0.002)


class Video(unittest.TestCase):
    def test_mp4(self):
        if shutil.which("ffprobe") is None:
            self.fail("ffprobe (Debian package ffmpeg) is needed")
        out = os.path.join(SCRATCH, "run.mp4")
        r = vmcs("render", OPEN, "--video", "--view", "top", "--fps", "5", "--speed", "4", "--start", "0", "--end", "8",
                 "--width", "640", "--height", "480", "--dpi", "80", "-o", out)
        self.assertEqual(r.returncode, 0, r.stderr)
        p = subprocess.run(["ffprobe", "-v", "error", "-count_frames", "-select_streams", "v:0", "-show_entries",
                            "stream=nb_read_frames,width,height,codec_name", "-of", "json", out],
                           capture_output=True, text=True, check=True)
        s = json.loads(p.stdout)["streams"][0]
        self.assertEqual((s["width"], s["height"], s["codec_name"]), (640, 480, "h264"))
        self.assertEqual(int(s["nb_read_frames"]), 11)  # t = 0, 0.8, ..., 8 s


class BadInput(unittest.TestCase):
    def expect_bad(self, args, words, output=None):
        r = vmcs(*args)
        self.assertEqual(r.returncode, 2, r.stdout + r.stderr)
        self.assertEqual(len(r.stderr.strip().splitlines()), 1, r.stderr)
        for w in words:
            self.assertIn(w, r.stderr)
        if output:
            self.assertFalse(os.path.exists(output))
            d = os.path.dirname(output)
            self.assertFalse([n for n in os.listdir(d) if ".partial" in n or n.startswith(".vmcs-render")])

    def test_render(self):
        out = os.path.join(SCRATCH, "bad.png")
        self.expect_bad(["render", os.path.join(SCRATCH, "nowhere"), "-o", out], ["recording.json"], out)
        self.expect_bad(["render", OPEN, "--time", "1e9", "-o", out], ["--time"], out)
        self.expect_bad(["render", OPEN, "--time", "nan", "-o", out], ["--time"], out)
        self.expect_bad(["render", OPEN, "--view", "side", "-o", out], ["--view"], out)
        self.expect_bad(["render", OPEN, "-o", os.path.join(SCRATCH, "no", "dir.png")], ["does not exist"])
        self.expect_bad(["render", OPEN, "-o", os.path.join(SCRATCH, "still.jpg")], ["--output", ".png"])
        self.expect_bad(["render", OPEN, "--video", "-o", os.path.join(SCRATCH, "video.png")], ["--output", ".mp4"])
        bad = os.path.join(SCRATCH, "corrupt-render")
        shutil.copytree(OPEN, bad)
        with open(os.path.join(bad, "obstacles.bin"), "wb") as f:
            f.write(b"junk")
        self.expect_bad(["render", bad, "-o", out], ["obstacles.bin"], out)

    @unittest.skipIf(NO_REPLAY, "the replay page is not built (-DVMCS_BUILD_REPLAY=OFF)")
    def test_replay(self):
        out = os.path.join(SCRATCH, "bad.html")
        bad = os.path.join(SCRATCH, "corrupt-replay")
        shutil.copytree(OPEN, bad)
        with open(os.path.join(bad, "recording.json"), "w") as f:
            f.write("{ not json")
        self.expect_bad(["replay", bad, "-o", out], ["recording.json"], out)
        self.expect_bad(["replay", OPEN, "--max-frames", "1", "-o", out], ["--max-frames"], out)

    def test_record_rate(self):
        self.expect_bad(["run", "--record", "--record-rate", "0", "-o", os.path.join(SCRATCH, "r0")], ["--record-rate"])
        self.expect_bad(["run", "--record", "--record-rate", "1000", "-o", os.path.join(SCRATCH, "r1")], ["--record-rate"])
        self.assertFalse(os.path.exists(os.path.join(SCRATCH, "r0")))


@unittest.skipIf(NO_REPLAY, "the replay page is not built (-DVMCS_BUILD_REPLAY=OFF)")
class Replay(unittest.TestCase):
    def test_page_is_self_contained_and_thinned(self):
        out = os.path.join(SCRATCH, "open.html")
        r = vmcs("replay", OPEN, "--max-frames", "100", "-o", out)
        self.assertEqual(r.returncode, 0, r.stderr)
        html = open(out, encoding="utf-8").read()
        for ref in ('src="http', "src='http", 'href="http', "<script src", '<link rel="stylesheet"'):
            self.assertNotIn(ref, html)
        self.assertIn("vmcs-data", html)
        start = html.index('<script id="vmcs-data" type="application/json">') + len('<script id="vmcs-data" type="application/json">')
        payload = json.loads(html[start:html.index("</script>", start)])
        self.assertEqual(payload["header"]["frames"], 100)
        self.assertEqual(payload["header"]["frames_recorded"], vr.load(OPEN).num_frames)


if __name__ == "__main__":
    unittest.main(argv=[sys.argv[0], "-v"])
