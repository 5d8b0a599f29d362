"""Reader for vmcs mission recordings (`vmcs run --record`; layout in docs/recording.md).

Needs only numpy. `load(run_dir)` returns a Recording with dense arrays:
  uv_pos[f, i, 3] (m), uv_load[f, i], believed_hops[f, i], true_hops[f, i],
  next_hops[f, i, 2] (UV ids, -1 gateway, -2 none), flags[f, i],
  target_pos[k, 3] (m), target_initial[k], target_spawn_frame[k] (first frame it appears),
  target_remaining(f) -> R_k at frame f for every target (NaN before it spawned),
  sensed_centres[n, 3] (m), sensed_time[n] (s), sensed_size (m): the station's sensed map
  (world.sensing_map; n = 0 without), each occupied cell with the time the station learnt it.

This is ``vmcs.recording`` (python/vmcs/recording.py, the one source of the reader); it
imports without the package's compiled extension. The build also ships it beside the
renderer as share/vmcs/python/vmcs_recording.py (apps/CMakeLists.txt), where
``vmcs render``'s script finds it without the package on PYTHONPATH.
"""

import json
import os

import numpy as np

FORMAT = "vmcs-recording"
VERSION = 1
FRAME_MAGIC = 0x52464D56
OBSTACLE_MAGIC = 0x424F4D56
SENSED_MAGIC = 0x4E534D56
SENSED = np.dtype([("pos", "<f4", 3), ("time", "<f4")])

FLAG_CONNECTED = 1
FLAG_OBSTACLE_COLLISION = 2
FLAG_UV_CONTACT = 4
GATEWAY = -1
NO_HOP = -2

FRAME_HEADER = np.dtype([("magic", "<u4"), ("time", "<f8"), ("n_spawns", "<u4"), ("n_updates", "<u4"),
                         ("obstacle_collisions", "<u4"), ("uv_contacts", "<u4")])
UV = np.dtype([("pos", "<f4", 3), ("load", "<f4"), ("believed_hops", "<i2"), ("true_hops", "<i2"),
               ("next_hops", "<i2", 2), ("flags", "u1"), ("pad", "u1", 3)])
SPAWN = np.dtype([("id", "<u4"), ("pos", "<f4", 3), ("initial", "<f4"), ("spawn_time", "<f4")])
UPDATE = np.dtype([("id", "<u4"), ("remaining", "<f4")])
assert FRAME_HEADER.itemsize == 28 and UV.itemsize == 28 and SPAWN.itemsize == 24 and UPDATE.itemsize == 8
assert SENSED.itemsize == 16


class RecordingError(Exception):
    """A recording that cannot be read; the message names the file."""


class Recording:
    def __init__(self, run_dir):
        self.run_dir = run_dir
        hp = os.path.join(run_dir, "recording.json")
        if not os.path.isfile(hp):
            raise RecordingError(f"{hp}: no recording here (expected a run folder written by 'vmcs run --record')")
        try:
            with open(hp) as f:
                self.header = json.load(f)
        except (OSError, ValueError) as e:
            raise RecordingError(f"{hp}: expected JSON ({e})") from None
        h = self.header
        if not isinstance(h, dict) or h.get("format") != FORMAT:
            raise RecordingError(f"{hp}: format: expected '{FORMAT}'")
        if h.get("version") != VERSION:
            raise RecordingError(f"{hp}: version: expected {VERSION}, got {h.get('version')!r}")
        for key in ("num_uvs", "frames", "num_targets", "capacity", "gateway_m", "station_m", "world", "obstacles"):
            if key not in h:
                raise RecordingError(f"{hp}: missing field '{key}'")
        self.num_uvs = int(h["num_uvs"])
        self.capacity = float(h["capacity"])
        self.comm_range = float(h.get("comm_range_m", 0.0))
        self.gateway = np.array(h["gateway_m"], dtype=float)
        self.station = np.array(h["station_m"], dtype=float)
        self.world_min = np.array(h["world"]["min_m"], dtype=float)
        self.world_max = np.array(h["world"]["max_m"], dtype=float)
        self._read_frames(os.path.join(run_dir, h.get("frames_file", "recording.bin")), int(h["frames"]),
                          int(h["num_targets"]))
        self._read_obstacles(os.path.join(run_dir, h["obstacles"].get("file", "obstacles.bin")))
        self._read_sensed(os.path.join(run_dir, "sensed.bin"), h.get("sensed"))
        self._read_routes(os.path.join(run_dir, "routes.jsonl"), h.get("routes"))

    def _read_frames(self, path, nframes, ntargets):
        try:
            buf = np.fromfile(path, dtype=np.uint8)
        except OSError as e:
            raise RecordingError(f"{path}: cannot read ({e})") from None
        n = self.num_uvs
        times, uvs, cols, contacts = [], [], [], []
        spawns, updates = [], []  # (frame index, records)
        at = 0
        while at < buf.size:
            if buf.size - at < FRAME_HEADER.itemsize:
                raise RecordingError(f"{path}: truncated frame header (frame {len(times)}, byte {at})")
            fh = np.frombuffer(buf, FRAME_HEADER, 1, at)[0]
            if fh["magic"] != FRAME_MAGIC:
                raise RecordingError(f"{path}: expected a frame start (frame {len(times)}, byte {at})")
            ns, nu = int(fh["n_spawns"]), int(fh["n_updates"])
            size = FRAME_HEADER.itemsize + n * UV.itemsize + ns * SPAWN.itemsize + nu * UPDATE.itemsize
            if ns > ntargets or nu > ntargets or buf.size - at < size:
                raise RecordingError(f"{path}: truncated frame (frame {len(times)}, byte {at})")
            p = at + FRAME_HEADER.itemsize
            uvs.append(np.frombuffer(buf, UV, n, p))
            p += n * UV.itemsize
            if ns:
                spawns.append((len(times), np.frombuffer(buf, SPAWN, ns, p)))
            p += ns * SPAWN.itemsize
            if nu:
                updates.append((len(times), np.frombuffer(buf, UPDATE, nu, p)))
            times.append(float(fh["time"]))
            cols.append(int(fh["obstacle_collisions"]))
            contacts.append(int(fh["uv_contacts"]))
            at += size
        if len(times) != nframes:
            raise RecordingError(f"{path}: expected {nframes} frames (recording.json), found {len(times)}")
        if nframes == 0:
            raise RecordingError(f"{path}: no frames")
        self.times = np.array(times)
        if np.any(np.diff(self.times) <= 0):
            raise RecordingError(f"{path}: expected frame times to increase")
        u = np.stack(uvs) if uvs else np.zeros((0, n), UV)
        self.uv_pos = u["pos"].astype(float)
        self.uv_load = u["load"].astype(float)
        self.believed_hops = u["believed_hops"].astype(int)
        self.true_hops = u["true_hops"].astype(int)
        self.next_hops = u["next_hops"].astype(int)
        self.flags = u["flags"].astype(int)
        self.obstacle_collisions = np.array(cols)
        self.uv_contacts = np.array(contacts)
        if not np.all(np.isfinite(self.uv_pos)) or not np.all(np.isfinite(self.uv_load)):
            raise RecordingError(f"{path}: expected finite UV positions and loads")
        self.num_targets = ntargets
        self.target_pos = np.full((ntargets, 3), np.nan)
        self.target_initial = np.full(ntargets, np.nan)
        self.target_spawn_time = np.full(ntargets, np.nan)
        self.target_spawn_frame = np.full(ntargets, np.iinfo(np.int64).max, dtype=np.int64)
        for f, s in spawns:
            ids = s["id"].astype(np.int64)
            if np.any(ids >= ntargets) or np.any(self.target_spawn_frame[ids] != np.iinfo(np.int64).max):
                raise RecordingError(f"{path}: target spawned twice or id out of range (frame {f})")
            self.target_pos[ids] = s["pos"]
            self.target_initial[ids] = s["initial"]
            self.target_spawn_time[ids] = s["spawn_time"]
            self.target_spawn_frame[ids] = f
        # Remaining load changes as (frame, id, value), sorted by frame, for target_remaining().
        if updates:
            self._upd_frame = np.concatenate([np.full(len(r), f) for f, r in updates])
            self._upd_id = np.concatenate([r["id"].astype(np.int64) for _, r in updates])
            self._upd_val = np.concatenate([r["remaining"].astype(float) for _, r in updates])
        else:
            self._upd_frame = self._upd_id = np.zeros(0, dtype=np.int64)
            self._upd_val = np.zeros(0)
        if np.any(self._upd_id >= ntargets) or np.any(self.target_spawn_frame[self._upd_id] > self._upd_frame):
            raise RecordingError(f"{path}: update of a target not spawned yet")

    @staticmethod
    def _read_counted(path, magic, what, record_bytes):
        """A file of u32 magic, u32 count, then count records: its bytes and the count."""
        try:
            buf = np.fromfile(path, dtype=np.uint8)
        except OSError as e:
            raise RecordingError(f"{path}: cannot read ({e})") from None
        if buf.size < 8 or np.frombuffer(buf, "<u4", 1, 0)[0] != magic:
            raise RecordingError(f"{path}: expected {what}")
        count = int(np.frombuffer(buf, "<u4", 1, 4)[0])
        if buf.size != 8 + record_bytes * count:
            raise RecordingError(f"{path}: expected {8 + record_bytes * count} bytes, found {buf.size}")
        return buf, count

    def _read_obstacles(self, path):
        buf, count = self._read_counted(path, OBSTACLE_MAGIC, "an obstacle file (VMOB)", 6)
        ob = self.header["obstacles"]
        self.voxel_size = float(ob.get("resolution_m", 0.0))
        self.voxel_origin = np.array(ob.get("origin_m", [0, 0, 0]), dtype=float)
        self.voxel_cells = np.frombuffer(buf, "<u2", 3 * count, 8).reshape(count, 3).astype(np.int64)

    def _read_sensed(self, path, sh):
        self.sensed_centres = np.zeros((0, 3))
        self.sensed_time = np.zeros(0)
        self.sensed_size = 0.0
        if not isinstance(sh, dict):
            return  # no sensed map (world.sensing_map off, or a recording from before it)
        buf, count = self._read_counted(path, SENSED_MAGIC, "a sensed-map file (VMSN)", SENSED.itemsize)
        cells = np.frombuffer(buf, SENSED, count, 8)
        self.sensed_centres = cells["pos"].astype(float)
        self.sensed_time = cells["time"].astype(float)
        self.sensed_size = float(sh.get("resolution_m", 0.0))
        if not np.all(np.isfinite(self.sensed_centres)) or not np.all(np.isfinite(self.sensed_time)):
            raise RecordingError(f"{path}: expected finite cell centres and times")

    def _read_routes(self, path, rh):
        """routes.jsonl (planning schemes): every plan, [(time, uv, reason, waypoints (k, 3))], in time order."""
        self.routes = []
        if not isinstance(rh, dict):
            return  # a scheme that plans no routes, or a recording from before routes were recorded
        try:
            with open(path) as f:
                lines = f.read().splitlines()
        except OSError as e:
            raise RecordingError(f"{path}: cannot read ({e})") from None
        for k, line in enumerate(lines, 1):
            if not line.strip():
                continue
            try:
                j = json.loads(line)
                uv, t = int(j["uv"]), float(j["time"])
                w = np.array(j["waypoints"], dtype=float).reshape(-1, 3)
                reason = str(j["reason"])
            except (ValueError, KeyError, TypeError) as e:
                raise RecordingError(f"{path}: line {k}: expected {{uv, time, plan, reason, waypoints}} ({e})") from None
            if not 0 <= uv < self.num_uvs or not np.isfinite(t) or not np.all(np.isfinite(w)):
                raise RecordingError(f"{path}: line {k}: expected a UV id below {self.num_uvs}, a finite time and "
                                     "finite waypoints")
            self.routes.append((t, uv, reason, w))

    def routes_at(self, t, window=None):
        """{uv: (current route, [past routes within window s])} of the plans made by time t."""
        out = {}
        for rt, uv, reason, w in self.routes:
            if rt > t + 1e-9:
                break
            cur, past = out.get(uv, (None, []))
            if cur is not None and (window is None or rt >= t - window):
                past.append(cur)
            out[uv] = ((rt, reason, w), past)
        return out

    @property
    def num_frames(self):
        return self.times.size

    def voxel_centres(self):
        """Centres of the recorded obstacle voxels, world frame, m (shape (n, 3))."""
        return self.voxel_origin + (self.voxel_cells + 0.5) * self.voxel_size

    def frame_at(self, t):
        """Index of the last frame at or before time t (s), clamped to the recording."""
        return int(np.clip(np.searchsorted(self.times, t + 1e-9, side="right") - 1, 0, self.num_frames - 1))

    def target_remaining(self, f):
        """R_k of every target at frame f (load units); NaN for targets not spawned by then."""
        r = np.where(self.target_spawn_frame <= f, self.target_initial, np.nan)
        m = self._upd_frame <= f
        # Updates are in frame order, so assigning in order leaves the latest value.
        r[self._upd_id[m]] = self._upd_val[m]
        return r


def load(run_dir):
    return Recording(run_dir)
