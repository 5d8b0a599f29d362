"""Headless stills and videos of a recorded vmcs mission (matplotlib, Agg backend).

Normally run through `vmcs render RUN_DIR ...`, which checks the arguments first; it can
also be run directly with Debian's python3: python3 vmcs_render.py RUN_DIR --time T -o out.png
(from the source tree with the vmcs package on PYTHONPATH, e.g. PYTHONPATH=build/python: the
recording reader is vmcs.recording).

Exit status: 0 written, 2 bad input (a missing or corrupt recording, a bad argument),
1 anything else. Output files appear whole or not at all (written beside, then renamed).
"""

import argparse
import os
import sys
import tempfile

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib import animation, cm, colors  # noqa: E402
from matplotlib.lines import Line2D  # noqa: E402
from mpl_toolkits.axes_grid1.anchored_artists import AnchoredSizeBar  # noqa: E402

# The recording reader is vmcs.recording (python/vmcs/recording.py). `vmcs render` runs this
# script from share/vmcs/python, where the build ships a copy of it as vmcs_recording.py (this
# script's folder is the first entry of sys.path); elsewhere (the source tree) it comes from
# the package: PYTHONPATH=build/python, or the package installed.
try:
    import vmcs_recording as vr  # noqa: E402
except ImportError:
    try:
        from vmcs import recording as vr  # noqa: E402
    except ImportError as e:
        sys.exit(f"vmcs_render.py: the recording reader is not importable ({e}): put the vmcs package on "
                 "PYTHONPATH (PYTHONPATH=build/python) or install it (cmake --install build)")

LOAD_CMAP = colors.LinearSegmentedColormap.from_list("load", ["#1f4fd1", "#8a3fb0", "#d62020"])  # blue -> red
HEIGHT_CMAP = cm.get_cmap("YlOrBr") if hasattr(cm, "get_cmap") else matplotlib.colormaps["YlOrBr"]
TRAIL_COLORS = ["#5c7fa8", "#7a9a3a", "#a0619a", "#3a9a8f", "#b07a3a", "#6a6ab0", "#9a4a4a", "#4a8ab0"]
SENSED_COLOR = "#0aa5c0"  # cyan: apart from the obstacles' yellow-brown height map
MAX_3D_VOXELS = 6000  # coarsen the obstacle surface above this many cubes (matplotlib draws each face)


class UsageError(Exception):
    pass


def coarse_voxels(rec, limit):
    """Occupied cells on a grid coarsened by a power of two until at most `limit` remain.
    Returns (cells int array (n, 3), cell size m, origin m)."""
    cells = rec.voxel_cells
    size = rec.voxel_size
    factor = 1
    while cells.shape[0] > limit:
        factor *= 2
        cells = np.unique(rec.voxel_cells // factor, axis=0)
    return cells, size * factor, rec.voxel_origin


def cube_faces(cells, size, origin):
    """Exposed faces of the cubes (faces between two occupied cells are dropped)."""
    occupied = set(map(tuple, cells.tolist()))
    corners = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0], [0, 0, 1], [1, 0, 1], [1, 1, 1], [0, 1, 1]], float)
    faces = [((-1, 0, 0), [0, 3, 7, 4]), ((1, 0, 0), [1, 2, 6, 5]), ((0, -1, 0), [0, 1, 5, 4]),
             ((0, 1, 0), [3, 2, 6, 7]), ((0, 0, -1), [0, 1, 2, 3]), ((0, 0, 1), [4, 5, 6, 7])]
    polys, heights = [], []
    for c in cells.tolist():
        base = origin + np.array(c, float) * size
        for (dx, dy, dz), idx in faces:
            if (c[0] + dx, c[1] + dy, c[2] + dz) in occupied:
                continue
            polys.append(base + corners[idx] * size)
            heights.append(base[2] + 0.5 * size)
    return polys, np.array(heights)


class Scene:
    """One figure: static layers (obstacles, gateway, station) drawn once, mission layers per frame."""

    def __init__(self, rec, view, trail, size_px, dpi, labels, sensed=True, routes=True):
        self.rec, self.view, self.trail, self.labels, self.routes = rec, view, trail, labels, routes
        self.sensed = sensed and rec.sensed_time.size > 0
        self.fig = plt.figure(figsize=(size_px[0] / dpi, size_px[1] / dpi), dpi=dpi)
        self.dyn = []
        lo, hi = rec.world_min, rec.world_max
        zmax = rec.voxel_origin[2] + (rec.voxel_cells[:, 2].max() + 1) * rec.voxel_size if rec.voxel_cells.size else hi[2]
        self.hnorm = colors.Normalize(lo[2], max(min(hi[2], zmax), lo[2] + 1e-6))
        if view == "3d":
            self.ax = self.fig.add_subplot(111, projection="3d")
            self.ax.set_xlim(lo[0], hi[0])
            self.ax.set_ylim(lo[1], hi[1])
            self.ax.set_zlim(lo[2], hi[2])
            self.ax.set_box_aspect(tuple(hi - lo))
            self.ax.set_xlabel("x [m]")
            self.ax.set_ylabel("y [m]")
            self.ax.set_zlabel("z [m]")
            from matplotlib.ticker import MaxNLocator

            self.ax.zaxis.set_major_locator(MaxNLocator(4))  # flat worlds have a short z axis
            self.ax.view_init(elev=28, azim=-60)
            # Draw layers in zorder (obstacles under the swarm) rather than by depth, so the
            # UVs, links and labels stay visible inside a forest.
            self.ax.computed_zorder = False
        else:
            self.ax = self.fig.add_subplot(111)
            self.ax.set_xlim(lo[0], hi[0])
            self.ax.set_ylim(lo[1], hi[1])
            self.ax.set_aspect("equal")
            self.ax.set_xlabel("x [m]")
            self.ax.set_ylabel("y [m]")
            self.ax.set_facecolor("#f7f7f4")
        self._draw_static()
        self.title = self.fig.suptitle("")

    # -- static layers
    def _draw_static(self):
        rec, ax = self.rec, self.ax
        if rec.voxel_cells.size:
            if self.view == "3d":
                from mpl_toolkits.mplot3d.art3d import Poly3DCollection

                cells, size, origin = coarse_voxels(rec, MAX_3D_VOXELS)
                polys, heights = cube_faces(cells, size, origin)
                col = Poly3DCollection(polys, facecolors=HEIGHT_CMAP(self.hnorm(heights)), edgecolors="none",
                                       linewidths=0, alpha=0.35, zorder=1)
                ax.add_collection3d(col)
            else:
                # Height of the highest occupied voxel per column.
                c = rec.voxel_cells
                nx, ny = c[:, 0].max() + 1, c[:, 1].max() + 1
                top = np.full((ny, nx), np.nan)
                z = rec.voxel_origin[2] + (c[:, 2] + 1) * rec.voxel_size
                order = np.argsort(z)
                top[c[order, 1], c[order, 0]] = z[order]
                ext = [rec.voxel_origin[0], rec.voxel_origin[0] + nx * rec.voxel_size, rec.voxel_origin[1],
                       rec.voxel_origin[1] + ny * rec.voxel_size]
                im = ax.imshow(top, origin="lower", extent=ext, cmap=HEIGHT_CMAP, norm=self.hnorm,
                               interpolation="nearest", zorder=1)
                cb = self.fig.colorbar(im, ax=ax, fraction=0.035, pad=0.02)
                cb.set_label("obstacle top [m]")
        g, s = rec.gateway, rec.station
        self._point(g, marker="^", s=160, c="black", zorder=6)
        if np.linalg.norm(g - s) > 1e-6:
            self._point(s, marker="s", s=110, c="#2a9d2a", zorder=6)
        else:
            self._point(s, marker="s", s=40, c="#2a9d2a", zorder=7)
        sm = cm.ScalarMappable(norm=colors.Normalize(0, rec.capacity), cmap=LOAD_CMAP)
        cb = self.fig.colorbar(sm, ax=ax, fraction=0.035, pad=0.06 if self.view == "3d" else 0.1, location="bottom", shrink=0.6)
        cb.set_label("UV load (capacity %g)" % rec.capacity)
        handles = [
            Line2D([], [], marker="^", ls="", color="black", markersize=9, label="gateway"),
            Line2D([], [], marker="s", ls="", color="#2a9d2a", markersize=8, label="station"),
            Line2D([], [], marker="o", ls="", color=LOAD_CMAP(0.5), markersize=7, label="UV (colour = load)"),
            Line2D([], [], marker="o", ls="", mfc="#f2b632", mec="#8a5a00", markersize=9, label="target (size = load)"),
            Line2D([], [], color="#444444", lw=0.9, label="link to next hop"),
            Line2D([], [], color="#5c7fa8", lw=1.0, label="trajectory (last %g s)" % self.trail),
            Line2D([], [], marker="x", ls="", color="red", markersize=8, label="collision"),
        ]
        if rec.voxel_cells.size and self.view == "3d":
            handles.append(Line2D([], [], marker="s", ls="", color=HEIGHT_CMAP(0.6), markersize=8,
                                  label="obstacle (shade = height)"))
        if self.sensed:
            handles.append(Line2D([], [], marker="s", ls="", color=SENSED_COLOR, markersize=5,
                                  label="mapped by the station (occupied)"))
        if self.routes and self.rec.routes:
            handles.append(Line2D([], [], color="#5c7fa8", lw=1.4, ls="--", label="planned route (current)"))
            handles.append(Line2D([], [], color="#5c7fa8", lw=0.8, ls=(0, (2, 2)), alpha=0.4,
                                  label="replaced route (last %g s)" % self.trail))
            handles.append(Line2D([], [], marker="D", ls="", mfc="none", mec="#5c7fa8", markersize=6,
                                  label="replan"))
        self.ax.legend(handles=handles, loc="upper left", fontsize=7, framealpha=0.85)
        if self.view == "top":
            span = self.rec.world_max[0] - self.rec.world_min[0]
            bar = nice_length(span / 5)
            self.ax.add_artist(AnchoredSizeBar(self.ax.transData, bar, "%g m" % bar, "lower right", pad=0.4,
                                               frameon=True, size_vertical=span / 300))
        else:
            lo = self.rec.world_min
            bar = nice_length((self.rec.world_max[0] - lo[0]) / 5)
            self.ax.plot([lo[0], lo[0] + bar], [lo[1], lo[1]], [lo[2], lo[2]], color="black", lw=3)
            self.ax.text(lo[0] + bar / 2, lo[1], lo[2], "%g m" % bar, fontsize=8, ha="center", va="bottom")

    def _point(self, p, **kw):
        if self.view == "3d":
            return self.ax.scatter([p[0]], [p[1]], [p[2]], depthshade=False, **kw)
        return self.ax.scatter([p[0]], [p[1]], **kw)

    # -- per-frame layers
    def clear(self):
        for a in self.dyn:
            a.remove()
        self.dyn = []

    def _plot(self, xyz, **kw):
        if self.view == "3d":
            (line,) = self.ax.plot(xyz[:, 0], xyz[:, 1], xyz[:, 2], **kw)
        else:
            (line,) = self.ax.plot(xyz[:, 0], xyz[:, 1], **kw)
        self.dyn.append(line)

    def _scatter(self, xyz, **kw):
        if self.view == "3d":
            a = self.ax.scatter(xyz[:, 0], xyz[:, 1], xyz[:, 2], depthshade=False, **kw)
        else:
            a = self.ax.scatter(xyz[:, 0], xyz[:, 1], **kw)
        self.dyn.append(a)

    def _text(self, p, s, **kw):
        if self.view == "3d":
            a = self.ax.text(p[0], p[1], p[2], s, **kw)
        else:
            a = self.ax.text(p[0], p[1], s, **kw)
        self.dyn.append(a)

    def draw(self, f):
        rec = self.rec
        self.clear()
        t = rec.times[f]
        # Targets: sized by remaining load; emptied ones as small grey rings.
        rem = rec.target_remaining(f)
        live = np.isfinite(rem) & (rem > 0)
        empty = np.isfinite(rem) & (rem <= 0)
        lmax = max(float(np.nanmax(rec.target_initial)) if rec.num_targets else 1.0, 1.0)
        if live.any():
            self._scatter(rec.target_pos[live], s=20 + 280 * rem[live] / lmax, c="#f2b632", edgecolors="#8a5a00",
                          linewidths=0.8, alpha=0.9, zorder=4)
        if empty.any():
            self._scatter(rec.target_pos[empty], s=14, facecolors="none", edgecolors="#9a9a9a", linewidths=0.6,
                          zorder=3)
        # The station's sensed map: the occupied cells it had learnt by this frame's time.
        if self.sensed:
            known = rec.sensed_time <= t + 1e-6 + 1e-7 * abs(t)  # the cell times are f32
            if known.any():
                self._scatter(rec.sensed_centres[known], s=6 if self.view == "3d" else 4, marker="s", c=SENSED_COLOR,
                              linewidths=0, alpha=0.55, zorder=2)
        # Trajectories over the window.
        f0 = rec.frame_at(t - self.trail)
        pos = rec.uv_pos
        for i in range(rec.num_uvs):
            if f > f0:
                self._plot(pos[f0:f + 1, i], color=TRAIL_COLORS[i % len(TRAIL_COLORS)], lw=1.0, alpha=0.75, zorder=2)
        # Planned routes (centralized-ompl): each UV's current route, the ones it replaced within
        # the trail window faded, and a marker where each replan in the window started.
        if self.routes and rec.routes:
            for uv, (cur, past) in rec.routes_at(t, self.trail).items():
                col = TRAIL_COLORS[uv % len(TRAIL_COLORS)]
                for _, _, w in past:
                    if len(w) > 1:
                        self._plot(w, color=col, lw=0.8, alpha=0.3, ls=(0, (2, 2)), zorder=2)
                rt, _, w = cur
                if len(w) > 1:
                    self._plot(w, color=col, lw=1.4, alpha=0.9, ls="--", zorder=3)
                starts = [r[2][0] for r in past + [cur] if len(r[2]) and r[0] >= t - self.trail]
                if starts:
                    self._scatter(np.array(starts), s=30, marker="D", facecolors="none", edgecolors=col,
                                  linewidths=1.0, zorder=5)
        # Links to next hops.
        p = pos[f]
        for i in range(rec.num_uvs):
            for h in rec.next_hops[f, i]:
                if h == vr.NO_HOP:
                    continue
                q = rec.gateway if h == vr.GATEWAY else p[h]
                self._plot(np.array([p[i], q]), color="#444444", lw=0.9, alpha=0.8, zorder=3)
        # UVs coloured by load.
        frac = np.clip(rec.uv_load[f] / rec.capacity, 0, 1)
        self._scatter(p, s=42, c=LOAD_CMAP(frac), edgecolors="black", linewidths=0.5, zorder=5)
        hit = (rec.flags[f] & vr.FLAG_OBSTACLE_COLLISION) != 0
        if hit.any():
            self._scatter(p[hit], s=90, marker="x", c="red", linewidths=1.6, zorder=6)
        if self.labels:
            for i in range(rec.num_uvs):
                self._text(p[i], " %d:%.0f" % (i, rec.uv_load[f, i]), fontsize=6.5, color="#111111", zorder=7)
        conn = np.mean((rec.flags[f] & vr.FLAG_CONNECTED) != 0)
        k = np.nansum(np.where(live, rem, 0.0))
        plans = sum(1 for r in rec.routes if r[0] <= t + 1e-9)
        self.title.set_text("%s, seed %s, t = %.1f s | remaining load K = %.0f | connected %.0f%% | collisions %d%s"
                            % (rec.header.get("scheme", "?"), rec.header.get("seed", "?"), t, k, 100 * conn,
                               rec.obstacle_collisions[f], " | routes planned %d" % plans if rec.routes else ""))
        self.title.set_fontsize(9)


def nice_length(x):
    """1, 2 or 5 times a power of ten, at most x."""
    e = 10 ** np.floor(np.log10(max(x, 1e-9)))
    for m in (5, 2, 1):
        if m * e <= x:
            return float(m * e)
    return float(e)


def atomic_target(path):
    d = os.path.dirname(os.path.abspath(path)) or "."
    if not os.path.isdir(d):
        raise UsageError(f"{path}: output folder {d} does not exist")
    if not os.access(d, os.W_OK):
        raise UsageError(f"{path}: output folder {d} is not writable")
    ext = os.path.splitext(path)[1]
    fd, tmp = tempfile.mkstemp(prefix=".vmcs-render-", suffix=ext, dir=d)
    os.close(fd)
    umask = os.umask(0)
    os.umask(umask)
    os.chmod(tmp, 0o666 & ~umask)  # mkstemp makes 0600; outputs get the usual permissions
    return tmp


def render_still(rec, args):
    f = rec.frame_at(args.time)
    scene = Scene(rec, args.view, args.trail, (args.width, args.height), args.dpi, not args.no_labels,
                  not args.no_sensed, not args.no_routes)
    scene.draw(f)
    tmp = atomic_target(args.output)
    try:
        scene.fig.savefig(tmp, dpi=args.dpi, format="png")
        os.replace(tmp, args.output)
    finally:
        if os.path.exists(tmp):
            os.remove(tmp)
    plt.close(scene.fig)
    print("vmcs render: %s (%s view, t = %.2f s, frame %d of %d)" % (args.output, args.view, rec.times[f], f + 1,
                                                                      rec.num_frames))


def render_video(rec, args):
    if not animation.FFMpegWriter.isAvailable():
        raise UsageError("--video: ffmpeg not found on PATH (Debian package ffmpeg)")
    t0 = rec.times[0] if args.start is None else args.start
    t1 = rec.times[-1] if args.end is None else args.end
    if t1 < t0:
        raise UsageError(f"--end: expected a time after --start ({t0:g} s), got {t1:g} s")
    dt = args.speed / args.fps  # simulated s per video frame
    times = np.arange(t0, t1 + 1e-9, dt)
    frames = [rec.frame_at(t) for t in times]
    scene = Scene(rec, args.view, args.trail, (args.width, args.height), args.dpi, not args.no_labels,
                  not args.no_sensed, not args.no_routes)
    tmp = atomic_target(args.output)
    writer = animation.FFMpegWriter(fps=args.fps, codec="libx264", bitrate=-1,
                                    extra_args=["-pix_fmt", "yuv420p", "-preset", "veryfast"])
    try:
        with writer.saving(scene.fig, tmp, args.dpi):
            for n, f in enumerate(frames):
                scene.draw(f)
                writer.grab_frame()
                if args.progress and (n % 20 == 0 or n + 1 == len(frames)):
                    sys.stderr.write("\r  frame %d / %d" % (n + 1, len(frames)))
                    sys.stderr.flush()
        if args.progress:
            sys.stderr.write("\n")
        os.replace(tmp, args.output)
    finally:
        if os.path.exists(tmp):
            os.remove(tmp)
    plt.close(scene.fig)
    print("vmcs render: %s (%d frames at %g fps, %s view, t = %.1f-%.1f s, %gx speed)"
          % (args.output, len(frames), args.fps, args.view, times[0], times[-1], args.speed))


def parse(argv):
    p = argparse.ArgumentParser(prog="vmcs render", description=__doc__.split("\n")[0])
    p.add_argument("run_dir")
    p.add_argument("--time", type=float, default=None, help="simulated time of the still, s (default: the last frame)")
    p.add_argument("--view", choices=["3d", "top"], default="3d")
    p.add_argument("-o", "--output", required=True)
    p.add_argument("--trail", type=float, default=10.0, help="trajectory window before --time, s")
    p.add_argument("--width", type=int, default=1600, help="pixels")
    p.add_argument("--height", type=int, default=1200, help="pixels")
    p.add_argument("--dpi", type=int, default=150)
    p.add_argument("--no-labels", action="store_true")
    p.add_argument("--no-sensed", action="store_true",
                   help="leave out the station's sensed map (drawn when the run had world.sensing_map)")
    p.add_argument("--no-routes", action="store_true",
                   help="hide planned routes and replans (centralized-ompl recordings)")
    p.add_argument("--video", action="store_true", help="write an MP4 (ffmpeg) instead of a still")
    p.add_argument("--fps", type=float, default=10.0)
    p.add_argument("--speed", type=float, default=1.0, help="simulated seconds per video second")
    p.add_argument("--start", type=float, default=None, help="video start, s")
    p.add_argument("--end", type=float, default=None, help="video end, s")
    p.add_argument("--progress", action="store_true")
    a = p.parse_args(argv)
    for name in ("time", "trail", "fps", "speed", "start", "end"):
        v = getattr(a, name)
        if v is not None and not np.isfinite(v):
            raise UsageError(f"--{name}: expected a finite number, got {v}")
    if a.trail < 0 or a.fps <= 0 or a.speed <= 0:
        raise UsageError("--trail: expected >= 0 s; --fps, --speed: expected > 0")
    if not (64 <= a.width <= 8000 and 64 <= a.height <= 8000 and 20 <= a.dpi <= 1200):
        raise UsageError("--width/--height: expected 64-8000 pixels; --dpi: expected 20-1200")
    return a


def main(argv):
    try:
        args = parse(argv)
        rec = vr.load(args.run_dir)
        if args.time is None:
            args.time = float(rec.times[-1])
        if not (rec.times[0] - 1e-9 <= args.time <= rec.times[-1] + 1e-9) and not args.video:
            raise UsageError("--time: expected a time in [%g, %g] s (the recording), got %g"
                             % (rec.times[0], rec.times[-1], args.time))
        if args.video:
            render_video(rec, args)
        else:
            render_still(rec, args)
        return 0
    except (vr.RecordingError, UsageError) as e:
        sys.stderr.write("vmcs render: error: %s\n" % e)
        return 2


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
