"""One spinning-lidar scan, converted with its origin: a 16-beam sensor (vertical field
-15..+15 deg, 1800 columns; a Velodyne VLP-16 pattern) 1.8 m above the ground of a car
park, with buildings 6-8 m tall 13-19 m away, parked cars and lamp posts. Rays are cast
against the boxes (nearest hit, 5 mm range noise); rays into the sky return nothing (dropped,
as a driver drops no-returns). Written as scan.pcd with VIEWPOINT = the sensor;
`vmcs map convert --sensor-origin` marks each ray's cells free and its end occupied: only the
fan is known (~90% of the box unknown: the ground beyond 6 m lies below the fan, the sky
above it, and beyond ~3 m the beams are further apart than a cell).

    python3 single_scan.py && vmcs map convert scan.pcd -o scan.bt --resolution 0.1 \
        --sensor-origin 0,0,1.8
"""
import math
import random

from cloudio import write_pcd

ORIGIN = (0.0, 0.0, 1.8)
# axis-aligned boxes (min, max), m: the ground, buildings, cars, lamp posts
BOXES = [
    ((-20, -20, -0.3), (20, 20, 0.0)),
    ((12, -12, 0), (19, 8, 8)), ((-19, -15, 0), (-13, 4, 6)), ((-8, 13, 0), (10, 19, 7)),
    ((-4, -19, 0), (8, -14, 6)),
    ((3, 2, 0), (7.5, 3.8, 1.5)), ((3, 5, 0), (7.5, 6.8, 1.5)), ((-6, -4, 0), (-1.5, -2.2, 1.6)),
    ((-8, 6, 0), (-3.5, 7.8, 1.4)), ((7, -6, 0), (11.5, -4.2, 1.5)),
    ((6, -1, 0), (6.2, -0.8, 5)), ((-4, 10, 0), (-3.8, 10.2, 5)), ((-10, -9, 0), (-9.8, -8.8, 5)),
]
BEAMS, COLUMNS, HALF_FOV = 16, 1800, 15.0


def hit(o, d):
    """Nearest t > 0 where o + t d enters one of BOXES (slab method), or None."""
    best = None
    for lo, hi in BOXES:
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


def cloud():
    rng = random.Random(34)
    pts = []
    for b in range(BEAMS):
        el = math.radians(-HALF_FOV + 2 * HALF_FOV * b / (BEAMS - 1))
        for c in range(COLUMNS):
            az = 2 * math.pi * c / COLUMNS
            d = (math.cos(el) * math.cos(az), math.cos(el) * math.sin(az), math.sin(el))
            t = hit(ORIGIN, d)
            if t is None or t > 120:
                continue  # the sky: no return
            t += rng.gauss(0, 0.005)
            pts.append(tuple(ORIGIN[k] + t * d[k] for k in range(3)))
    return pts


if __name__ == "__main__":
    pts = cloud()
    write_pcd("scan.pcd", pts, viewpoint=ORIGIN)
    print(f"scan.pcd: {len(pts)} points, sensor at {ORIGIN}")
