"""The map corpus: real maps as users bring them, made from point clouds with `vmcs map convert`.

Each map is a deterministic point cloud (fixed seeds, stdlib only, no numpy) written as a
binary PCD, then converted the way its kind of data is converted in the field:

- ``corridor``: a narrow indoor corridor (8 cm voxels, 0.45-0.65 m half-width, door frames,
  a cabinet, a duct, a door recess, a ceiling, negative coordinates), one scan with its
  sensor origin;
- ``pillars``: a hall with 48 round pillars exported as points only (no sensor pose): no cell
  is observed free, about 91 % of the box is unknown;
- ``scan``: one 16-beam spinning-lidar scan of a car park, converted with its origin: free
  only along the rays, about 91 % unknown;
- ``apartment``: three rooms joined by doors, one scan per room, converted as a scan list
  (each cloud with where its sensor stood);
- ``campus``: a campus-size outdoor map (292 x 168 x 26 m at 0.2 m, about 2.3 M points: ground,
  buildings, trees), exported as points only, the size of OctoMap's best-known outdoor
  datasets.

``build(out_dir, vmcs)`` writes the clouds and converts them; ``scripts/make_corpus.py`` is its
command line. The maps themselves are not committed: they are made where they are used
(tests/scripts/test_corpus.py, the corpus experiment).
"""

import array
import math
import os
import random
import struct
import subprocess

__all__ = ["MAPS", "build", "main", "write_pcd", "corridor", "pillars", "single_scan", "apartment", "campus"]


def write_pcd(path, points, viewpoint=None):
    """Binary PCD v0.7 (PCL's layout: FIELDS x y z, TYPE F, SIZE 4) with VIEWPOINT tx ty tz 1 0 0 0.
    @p points: (x, y, z) tuples, or a flat array('f') x0 y0 z0 x1 ... (large clouds)."""
    vp = viewpoint or (0.0, 0.0, 0.0)
    flat = isinstance(points, array.array)
    n = len(points) // 3 if flat else len(points)
    header = (
        "# .PCD v0.7 - Point Cloud Data file format\n"
        "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\n"
        f"WIDTH {n}\nHEIGHT 1\n"
        f"VIEWPOINT {vp[0]} {vp[1]} {vp[2]} 1 0 0 0\n"
        f"POINTS {n}\nDATA binary\n"
    )
    with open(path, "wb") as f:
        f.write(header.encode())
        if flat:
            data = points if points.itemsize == 4 and points.typecode == "f" else array.array("f", points)
            if struct.pack("=I", 1) != struct.pack("<I", 1):  # PCD binary is little-endian
                data = array.array("f", data)
                data.byteswap()
            f.write(data.tobytes())
        else:
            f.write(b"".join(struct.pack("<fff", *p) for p in points))


def frange(a, b, step):
    """a, a + step, ... up to and including b (within half a step)."""
    n = int(round((b - a) / step))
    return [a + (b - a) * i / n for i in range(n + 1)] if n > 0 else [a]


def jitter(points, sd, seed):
    """Range noise of a real sensor: each coordinate + N(0, sd)."""
    rng = random.Random(seed)
    return [(x + rng.gauss(0, sd), y + rng.gauss(0, sd), z + rng.gauss(0, sd)) for x, y, z in points]


def first_hit(o, d, boxes):
    """Nearest t > 0 where the ray o + t d enters one of @p boxes ((min, max) pairs; slab method)."""
    best = None
    for lo, hi in boxes:
        t0, t1 = 1e-9, 1e9
        for a in range(3):
            if abs(d[a]) < 1e-12:
                if not lo[a] <= o[a] <= hi[a]:
                    break
                continue
            ta, tb = (lo[a] - o[a]) / d[a], (hi[a] - o[a]) / d[a]
            if ta > tb:
                ta, tb = tb, ta
            t0, t1 = max(t0, ta), min(t1, tb)
            if t0 > t1:
                break
        else:
            if best is None or t0 < best:
                best = t0
    return best


# --- corridor ---------------------------------------------------------------------------

CORRIDOR_ORIGIN = (-4.0, -3.2, 0.2)


def corridor():
    """A 20 m corridor at negative coordinates (x -14..6, centreline y = -3.2, floor z = -1,
    ceiling z = 1.4), surfaces every 3 cm with 5 mm noise; the scanner stood at CORRIDOR_ORIGIN."""
    x0, x1, yc, z0, z1, step = -14.0, 6.0, -3.2, -1.0, 1.4, 0.03

    def half_width(x):  # a 0.55 m corridor, door frames at 0.45, an alcove at 0.65
        for a, b, w in [(-14, -10, 0.55), (-10, -9.6, 0.45), (-9.6, -6, 0.6), (-6, -5.7, 0.45),
                        (-5.7, -1, 0.55), (-1, 1.5, 0.65), (1.5, 1.8, 0.45), (1.8, 6.01, 0.5)]:
            if a <= x < b:
                return w
        return 0.5

    pts = []
    xs = frange(x0, x1, step)
    for x in xs:
        w = half_width(x)
        for z in frange(z0, z1, step):  # side walls
            pts += [(x, yc - w, z), (x, yc + w, z)]
        for y in frange(yc - w, yc + w, step):  # floor and ceiling
            pts += [(x, y, z0), (x, y, z1)]
    for xa, xb in zip(xs, xs[1:]):  # the wall steps where the width changes
        wa, wb = half_width(xa), half_width(xb)
        if abs(wa - wb) > 1e-9:
            lo, hi = sorted((wa, wb))
            for s in (-1, 1):
                for d in frange(lo, hi, step):
                    for z in frange(z0, z1, step):
                        pts.append((xb, yc + s * d, z))
    for y in frange(yc - 0.6, yc + 0.6, step):  # end walls
        for z in frange(z0, z1, step):
            pts += [(x0, y, z), (x1, y, z)]
    for x in frange(-8.4, -7.6, step):  # a cabinet 0.8 x 0.25 x 1.2 m against the +y wall
        for z in frange(z0, z0 + 1.2, step):
            pts.append((x, yc + 0.6 - 0.25, z))
        for y in frange(yc + 0.35, yc + 0.6, step):
            pts.append((x, y, z0 + 1.2))
    for x in frange(-3.0, 3.0, step):  # a duct 0.3 x 0.2 m under the ceiling
        for y in frange(yc - 0.55, yc - 0.25, step):
            pts.append((x, y, z1 - 0.2))
        for z in frange(z1 - 0.2, z1, step):
            pts.append((x, yc - 0.25, z))
    # a door recess: the +y wall 0.25 m back over x in [0.2, 1.0]
    pts = [p for p in pts if not (0.2 < p[0] < 1.0 and abs(p[1] - (yc + 0.65)) < 1e-6)]
    for x in frange(0.2, 1.0, step):
        for z in frange(z0, z1, step):
            pts.append((x, yc + 0.9, z))
        for y in frange(yc + 0.65, yc + 0.9, step):
            pts += [(x, y, z0), (x, y, z1)]
    for y in frange(yc + 0.65, yc + 0.9, step):
        for z in frange(z0, z1, step):
            pts += [(0.2, y, z), (1.0, y, z)]
    return jitter(pts, 0.005, 34)


# --- pillars ----------------------------------------------------------------------------

def pillars():
    """A 20 x 15 m hall, floor z = 0.05, ceiling 3.55, 8 x 6 round pillars (r 0.25 m, every
    2.5 m), surfaces every 3-5 cm with 5 mm noise: a points-only export (no sensor pose)."""
    w, depth, h, r, pitch, z0 = 20.0, 15.0, 3.5, 0.25, 2.5, 0.05
    pts = []
    for x in frange(0.0, w, 0.05):
        for y in frange(0.0, depth, 0.05):
            pts += [(x, y, z0), (x, y, z0 + h)]
    n = int(2 * math.pi * r / 0.03)
    for i in range(8):
        for j in range(6):
            cx, cy = 1.25 + pitch * i, 1.25 + pitch * j
            for z in frange(z0, z0 + h, 0.03):
                for k in range(n):
                    a = 2 * math.pi * k / n
                    pts.append((cx + r * math.cos(a), cy + r * math.sin(a), z))
    return jitter(pts, 0.005, 34)


# --- one lidar scan ---------------------------------------------------------------------

SCAN_ORIGIN = (0.0, 0.0, 1.8)
_CAR_PARK = [
    ((-20, -20, -0.3), (20, 20, 0.0)),
    ((12, -12, 0), (19, 8, 8)), ((-19, -15, 0), (-13, 4, 6)), ((-8, 13, 0), (10, 19, 7)),
    ((-4, -19, 0), (8, -14, 6)),
    ((3, 2, 0), (7.5, 3.8, 1.5)), ((3, 5, 0), (7.5, 6.8, 1.5)), ((-6, -4, 0), (-1.5, -2.2, 1.6)),
    ((-8, 6, 0), (-3.5, 7.8, 1.4)), ((7, -6, 0), (11.5, -4.2, 1.5)),
    ((6, -1, 0), (6.2, -0.8, 5)), ((-4, 10, 0), (-3.8, 10.2, 5)), ((-10, -9, 0), (-9.8, -8.8, 5)),
]


def single_scan():
    """One VLP-16-like scan (16 beams over -15..+15 deg, 1800 columns) of a car park with
    buildings, cars and lamp posts, from SCAN_ORIGIN; no-returns (the sky) dropped."""
    rng = random.Random(34)
    pts = []
    beams, columns, half_fov = 16, 1800, 15.0
    for b in range(beams):
        el = math.radians(-half_fov + 2 * half_fov * b / (beams - 1))
        for c in range(columns):
            az = 2 * math.pi * c / columns
            d = (math.cos(el) * math.cos(az), math.cos(el) * math.sin(az), math.sin(el))
            t = first_hit(SCAN_ORIGIN, d, _CAR_PARK)
            if t is None or t > 120:
                continue
            t += rng.gauss(0, 0.005)
            pts.append(tuple(SCAN_ORIGIN[k] + t * d[k] for k in range(3)))
    return pts


# --- apartment --------------------------------------------------------------------------

def _apartment_boxes():
    """A 12 x 8 x 2.6 m flat: a living room (x 0..5) and two bedrooms (x 5..12, y 0..4 and
    4..8), 0.1 m walls, 0.9 x 2.0 m doors, a sofa, a table, two beds and a wardrobe."""
    t, h, door_h = 0.1, 2.6, 2.0
    b = [((-t, -t, -t), (12 + t, 8 + t, 0.0)), ((-t, -t, h), (12 + t, 8 + t, h + t)),  # floor, ceiling
         ((-t, -t, 0), (0, 8 + t, h)), ((12, -t, 0), (12 + t, 8 + t, h)),  # outer walls
         ((0, -t, 0), (12, 0, h)), ((0, 8, 0), (12, 8 + t, h))]
    # the wall at x = 5 with a door into each bedroom (y 1.0..1.9 and 5.5..6.4)
    b += [((5, 0, 0), (5 + t, 1.0, h)), ((5, 1.9, 0), (5 + t, 5.5, h)), ((5, 6.4, 0), (5 + t, 8, h)),
          ((5, 1.0, door_h), (5 + t, 1.9, h)), ((5, 5.5, door_h), (5 + t, 6.4, h))]
    # the wall at y = 4 between the bedrooms, a door at x 8.0..8.9
    b += [((5 + t, 4, 0), (8.0, 4 + t, h)), ((8.9, 4, 0), (12, 4 + t, h)), ((8.0, 4, door_h), (8.9, 4 + t, h))]
    # furniture
    b += [((0.3, 5.8, 0), (2.4, 6.7, 0.8)),      # sofa
          ((1.5, 1.5, 0.7), (3.0, 2.5, 0.75)),   # a table top
          ((9.5, 0.3, 0), (11.7, 2.0, 0.5)),     # bed 1
          ((9.5, 6.0, 0), (11.7, 7.7, 0.5)),     # bed 2
          ((5.2, 4.2, 0), (6.2, 4.8, 2.1))]      # wardrobe
    return b


APARTMENT_ORIGINS = [(2.5, 3.8, 1.3), (8.4, 2.1, 1.2), (8.6, 6.1, 1.4)]


def apartment():
    """Three scans of the flat, one per room (APARTMENT_ORIGINS): rays every 1.5 deg over
    -75..+75 deg of elevation, first hits with 5 mm noise. Returns [(points, origin), ...]."""
    boxes = _apartment_boxes()
    rng = random.Random(35)
    scans = []
    for o in APARTMENT_ORIGINS:
        pts = []
        for e in range(-50, 51):
            el = math.radians(1.5 * e)
            for a in range(240):
                az = math.radians(1.5 * a)
                d = (math.cos(el) * math.cos(az), math.cos(el) * math.sin(az), math.sin(el))
                tt = first_hit(o, d, boxes)
                if tt is None:
                    continue
                tt += rng.gauss(0, 0.005)
                pts.append(tuple(o[k] + tt * d[k] for k in range(3)))
        scans.append((pts, o))
    return scans


# --- campus -----------------------------------------------------------------------------

CAMPUS_SIZE = (292.0, 168.0, 26.0)


def _campus_layout():
    """Buildings ((x0, y0, x1, y1, height) in m) on a 4 x 3 grid of blocks between streets, and
    trees ((x, y) of each trunk) along the streets; the central plaza (20 m around the box
    centre) is left open for the gateway. Fixed seed."""
    rng = random.Random(36)
    w, d, _ = CAMPUS_SIZE
    cx, cy = w / 2, d / 2
    buildings, trees = [], []
    bw, bd, street = 62.0, 46.0, 12.0
    for i in range(4):
        for j in range(3):
            x0, y0 = 8.0 + i * (bw + street), 8.0 + j * (bd + street)
            for k in range(2):  # two buildings per block
                fx, fy = rng.uniform(14, 26), rng.uniform(12, 34)
                bx = x0 + k * (bw / 2) + rng.uniform(1, bw / 2 - fx - 1)
                by = y0 + rng.uniform(1, bd - fy - 1)
                h = rng.choice([6.0, 9.0, 12.0, 15.0, 18.0, 24.0])
                if math.hypot(bx + fx / 2 - cx, by + fy / 2 - cy) < 20 + max(fx, fy) / 2:
                    continue  # the plaza
                buildings.append((bx, by, bx + fx, by + fy, h))
    buildings[0] = buildings[0][:4] + (CAMPUS_SIZE[2],)  # one tower reaches the top of the box
    for j in range(4):  # rows of trees along the east-west streets
        y = 8.0 + j * (bd + street) - street / 2
        if not 0 < y < d:
            continue
        for x in frange(10.0, w - 10.0, 9.0):
            if math.hypot(x - cx, y - cy) > 22:
                trees.append((x + rng.uniform(-1, 1), y + rng.uniform(-1, 1)))
    return buildings, trees


def campus():
    """The campus as points only, every 0.2 m on each surface (ground, the buildings' walls
    and roofs, tree trunks r 0.25 m to 4 m and crowns r 2.5 m at 6.5 m), 5 mm noise; a flat
    array("f") (about 2.3 M points)."""
    rng = random.Random(37)
    g = rng.gauss
    out = array.array("f")
    add = out.extend
    step = 0.2
    w, d, _ = CAMPUS_SIZE
    buildings, trees = _campus_layout()
    xs, ys = frange(0.0, w, step), frange(0.0, d, step)
    for y in ys:  # the ground
        for x in xs:
            add((x, y, 0.0))
    for x0, y0, x1, y1, h in buildings:
        zs = frange(0.0, h, step)
        for x in frange(x0, x1, step):
            for z in zs:
                add((x, y0, z, x, y1, z))
            for y in frange(y0, y1, step):
                add((x, y, h))  # the roof
        for y in frange(y0, y1, step):
            for z in zs:
                add((x0, y, z, x1, y, z))
    n_crown = int(4 * math.pi * 2.5 ** 2 / step ** 2)
    golden = math.pi * (3 - math.sqrt(5))
    for tx, ty in trees:
        for z in frange(0.0, 4.0, step):
            for k in range(8):
                a = 2 * math.pi * k / 8
                add((tx + 0.25 * math.cos(a), ty + 0.25 * math.sin(a), z))
        for k in range(n_crown):  # a Fibonacci sphere
            zc = 1 - 2 * (k + 0.5) / n_crown
            r = math.sqrt(max(0.0, 1 - zc * zc))
            add((tx + 2.5 * r * math.cos(golden * k), ty + 2.5 * r * math.sin(golden * k), 6.5 + 2.5 * zc))
    for i in range(len(out)):
        out[i] += g(0, 0.005)
    return out


# --- the corpus -------------------------------------------------------------------------

# name -> (what it is, the `vmcs map convert` resolution)
MAPS = {
    "corridor": ("a narrow corridor with a ceiling at negative coordinates, one scan with its origin", 0.08),
    "pillars": ("a pillar hall exported as points only (no free cell, ~91% unknown)", 0.1),
    "scan": ("one spinning-lidar scan of a car park (free only along the rays, ~91% unknown)", 0.1),
    "apartment": ("three rooms joined by doors, one scan per room (a scan list)", 0.1),
    "campus": ("a campus-size outdoor map, 292 x 168 x 26 m, points only (~2.3 M points)", 0.2),
}


def _convert(vmcs, args):
    subprocess.run([str(vmcs), "map", "convert", *[str(a) for a in args]], check=True, stdout=subprocess.DEVNULL)


def build(out_dir, vmcs="vmcs", names=None):
    """Writes the clouds of @p names (default: every map of MAPS) into @p out_dir and converts
    each with @p vmcs (the binary); returns {name: path of its .bt}."""
    os.makedirs(out_dir, exist_ok=True)
    out = {}
    for name in names or list(MAPS):
        if name not in MAPS:
            raise ValueError(f"corpus map: expected one of {', '.join(MAPS)}, got {name!r}")
        res = MAPS[name][1]
        bt = os.path.join(out_dir, name + ".bt")
        if name == "corridor":
            cloud = os.path.join(out_dir, "corridor.pcd")
            write_pcd(cloud, corridor(), CORRIDOR_ORIGIN)
            o = CORRIDOR_ORIGIN
            _convert(vmcs, [cloud, "-o", bt, "--resolution", res, "--sensor-origin", f"{o[0]},{o[1]},{o[2]}"])
        elif name == "pillars":
            cloud = os.path.join(out_dir, "pillars.pcd")
            write_pcd(cloud, pillars())
            _convert(vmcs, [cloud, "-o", bt, "--resolution", res])
        elif name == "campus":
            cloud = os.path.join(out_dir, "campus.pcd")
            write_pcd(cloud, campus())
            _convert(vmcs, [cloud, "-o", bt, "--resolution", res])
        elif name == "scan":
            cloud = os.path.join(out_dir, "scan.pcd")
            write_pcd(cloud, single_scan(), SCAN_ORIGIN)
            o = SCAN_ORIGIN
            _convert(vmcs, [cloud, "-o", bt, "--resolution", res, "--sensor-origin", f"{o[0]},{o[1]},{o[2]}"])
        else:
            lines = ["scans:"]
            for k, (pts, o) in enumerate(apartment()):
                cloud = f"apartment-{k}.pcd"
                write_pcd(os.path.join(out_dir, cloud), pts, o)
                lines.append(f"  - {{cloud: {cloud}, origin: [{o[0]}, {o[1]}, {o[2]}]}}")
            listing = os.path.join(out_dir, "apartment.yaml")
            with open(listing, "w") as f:
                f.write("\n".join(lines) + "\n")
            _convert(vmcs, [listing, "-o", bt, "--resolution", res])
        out[name] = bt
    return out


def main(argv=None, prog="vmcs.corpus"):
    """The command line: writes and converts the corpus into OUT, prints one line per map."""
    import argparse
    import shutil

    p = argparse.ArgumentParser(prog=prog, description="Make the map corpus: clouds converted with vmcs map convert.")
    p.add_argument("out", help="output folder (created; the .pcd clouds and the .bt maps go there)")
    p.add_argument("--vmcs", default=shutil.which("vmcs") or "build/bin/vmcs", help="the vmcs binary (default: %(default)s)")
    p.add_argument("--only", nargs="+", choices=list(MAPS), help="these maps only (default: all)")
    a = p.parse_args(argv)
    if not os.path.exists(a.vmcs):
        p.error(f"--vmcs: no such file {a.vmcs!r}; expected the vmcs binary (build/bin/vmcs after scripts/setup.sh)")
    for name, path in build(a.out, a.vmcs, a.only).items():
        print(f"{name}: {path} ({MAPS[name][0]})")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
