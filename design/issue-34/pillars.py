"""A pillar field as a points-only cloud (an exported map, no sensor pose): a hall 20 x 15 m,
floor at z = 0.05 and ceiling at z = 3.55, with 0.25 m-radius round pillars every 2.5 m (8 x 6 of
them), surfaces sampled every 3-5 cm with 5 mm noise. Written as pillars.pcd without VIEWPOINT,
so `vmcs map convert` (no --sensor-origin) marks only the points' cells occupied: ~9% occupied,
~91% unknown, no free cell.

    python3 pillars.py && vmcs map convert pillars.pcd -o pillars.bt --resolution 0.1
"""
import math

from cloudio import frange, jitter, write_pcd

W, D, H, R, PITCH = 20.0, 15.0, 3.5, 0.25, 2.5
Z0 = 0.05  # the floor in the middle of a 0.1 m cell layer (noise does not make it two cells thick)


def cloud():
    pts = []
    for x in frange(0.0, W, 0.05):  # floor and ceiling
        for y in frange(0.0, D, 0.05):
            pts += [(x, y, Z0), (x, y, Z0 + H)]
    n = int(2 * math.pi * R / 0.03)
    for i in range(8):
        for j in range(6):
            cx, cy = 1.25 + PITCH * i, 1.25 + PITCH * j
            for z in frange(Z0, Z0 + H, 0.03):
                for k in range(n):
                    a = 2 * math.pi * k / n
                    pts.append((cx + R * math.cos(a), cy + R * math.sin(a), z))
    return jitter(pts, 0.005, 34)


if __name__ == "__main__":
    pts = cloud()
    write_pcd("pillars.pcd", pts)
    print(f"pillars.pcd: {len(pts)} points, no viewpoint")
