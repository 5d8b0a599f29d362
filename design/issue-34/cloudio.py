"""Point-cloud writers for the corpus scripts (stdlib only): binary PCD (PCL's layout,
FIELDS x y z, TYPE F, SIZE 4) with an optional VIEWPOINT, and .xyz text."""
import random
import struct


def write_pcd(path, points, viewpoint=None):
    """Binary PCD v0.7 that `vmcs map convert` reads; VIEWPOINT tx ty tz 1 0 0 0."""
    vp = viewpoint or (0.0, 0.0, 0.0)
    header = (
        "# .PCD v0.7 - Point Cloud Data file format\n"
        "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\n"
        f"WIDTH {len(points)}\nHEIGHT 1\n"
        f"VIEWPOINT {vp[0]} {vp[1]} {vp[2]} 1 0 0 0\n"
        f"POINTS {len(points)}\nDATA binary\n"
    )
    with open(path, "wb") as f:
        f.write(header.encode())
        f.write(b"".join(struct.pack("<fff", *p) for p in points))


def write_xyz(path, points):
    with open(path, "w") as f:
        for p in points:
            f.write(f"{p[0]:.4f} {p[1]:.4f} {p[2]:.4f}\n")


def frange(a, b, step):
    """a, a + step, ... up to and including b (within half a step)."""
    n = int(round((b - a) / step))
    return [a + (b - a) * i / n for i in range(n + 1)] if n > 0 else [a]


def jitter(points, sd, seed):
    """Range noise of a real sensor: each coordinate + N(0, sd)."""
    rng = random.Random(seed)
    return [(x + rng.gauss(0, sd), y + rng.gauss(0, sd), z + rng.gauss(0, sd)) for x, y, z in points]
