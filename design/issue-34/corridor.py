"""A narrow indoor corridor as a user brings it: one straight corridor 20 m long in a building
frame with negative coordinates (x -14..6, centreline y = -3.2, floor z = -1.0, ceiling z = 1.4),
half-width 0.45..0.65 m along its length (door frames narrow it, alcoves widen it; the free radius
from the centreline is 0.4..0.6 m once the 8 cm voxels are counted), a cabinet against one wall
a duct under the ceiling, and a door recess 0.8 m wide and 0.25 m deep in the +y wall at
x 0.2..1.0 (the one spot where a 0.5 m body has a few cm to spare). Walls, floor, ceiling and clutter sampled every 3 cm with 5 mm noise;
written as corridor.pcd with VIEWPOINT = the scanner, which stood at (-4, -3.2, 0.2).

    python3 corridor.py && vmcs map convert corridor.pcd -o corridor.bt --resolution 0.08 \
        --sensor-origin -4,-3.2,0.2
"""
from cloudio import frange, jitter, write_pcd

X0, X1, YC, Z0, Z1 = -14.0, 6.0, -3.2, -1.0, 1.4
STEP = 0.03
ORIGIN = (-4.0, -3.2, 0.2)


def half_width(x):
    # (x from, x to, half-width): a 0.55 m corridor, door frames at 0.45, an alcove at 0.65
    for a, b, w in [(-14, -10, 0.55), (-10, -9.6, 0.45), (-9.6, -6, 0.6), (-6, -5.7, 0.45),
                    (-5.7, -1, 0.55), (-1, 1.5, 0.65), (1.5, 1.8, 0.45), (1.8, 6.01, 0.5)]:
        if a <= x < b:
            return w
    return 0.5


def cloud():
    pts = []
    xs = frange(X0, X1, STEP)
    for x in xs:
        w = half_width(x)
        for z in frange(Z0, Z1, STEP):  # side walls
            pts += [(x, YC - w, z), (x, YC + w, z)]
        for y in frange(YC - w, YC + w, STEP):  # floor and ceiling
            pts += [(x, y, Z0), (x, y, Z1)]
    # the wall steps where the width changes (faces across the corridor)
    for x0, x1 in zip(xs, xs[1:]):
        w0, w1 = half_width(x0), half_width(x1)
        if abs(w0 - w1) > 1e-9:
            lo, hi = sorted((w0, w1))
            for s in (-1, 1):
                for d in frange(lo, hi, STEP):
                    for z in frange(Z0, Z1, STEP):
                        pts.append((x1, YC + s * d, z))
    for y in frange(YC - 0.6, YC + 0.6, STEP):  # end walls
        for z in frange(Z0, Z1, STEP):
            pts += [(X0, y, z), (X1, y, z)]
    # a cabinet 0.8 x 0.25 x 1.2 m against the +y wall at x = -8 (front face and top)
    for x in frange(-8.4, -7.6, STEP):
        for z in frange(Z0, Z0 + 1.2, STEP):
            pts.append((x, YC + 0.6 - 0.25, z))
        for y in frange(YC + 0.35, YC + 0.6, STEP):
            pts.append((x, y, Z0 + 1.2))
    # a duct 0.3 x 0.2 m under the ceiling along x in [-3, 3], at the -y side
    for x in frange(-3.0, 3.0, STEP):
        for y in frange(YC - 0.55, YC - 0.25, STEP):
            pts.append((x, y, Z1 - 0.2))
        for z in frange(Z1 - 0.2, Z1, STEP):
            pts.append((x, YC - 0.25, z))
    # the door recess: the +y wall moved 0.25 m back over x in [0.2, 1.0] (a door in its frame)
    pts = [p for p in pts if not (0.2 < p[0] < 1.0 and abs(p[1] - (YC + 0.65)) < 1e-6)]
    for x in frange(0.2, 1.0, STEP):
        for z in frange(Z0, Z1, STEP):
            pts.append((x, YC + 0.9, z))
        for y in frange(YC + 0.65, YC + 0.9, STEP):
            pts += [(x, y, Z0), (x, y, Z1)]
    for y in frange(YC + 0.65, YC + 0.9, STEP):
        for z in frange(Z0, Z1, STEP):
            pts += [(0.2, y, z), (1.0, y, z)]
    return jitter(pts, 0.005, 34)


if __name__ == "__main__":
    pts = cloud()
    write_pcd("corridor.pcd", pts, viewpoint=ORIGIN)
    print(f"corridor.pcd: {len(pts)} points, scanner at {ORIGIN}")
