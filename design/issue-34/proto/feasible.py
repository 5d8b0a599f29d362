"""How much room today's placement has: cells with free radius >= keep-out (today's fit), and
their share of the start ball (uvs.start_radius_m around the fitted gateway)."""
import math, sys
from survey import build_grid, edt, INF
path, keep, gw, R = sys.argv[1], float(sys.argv[2]), [float(v) for v in sys.argv[3].split(",")], float(sys.argv[4])
uo = (sys.argv[5] if len(sys.argv) > 5 else "occupied") == "occupied"
res, origin, dims, blocked, st = build_grid(path, uo, 1)
nx, ny, nz = dims
d2 = edt(blocked, dims)
hi = [origin[a] + dims[a] * res for a in range(3)]
n = 0; pts = []
for c in range(nx * ny * nz):
    i, j, k = c % nx, (c // nx) % ny, c // (nx * ny)
    p = (origin[0] + (i + .5) * res, origin[1] + (j + .5) * res, origin[2] + (k + .5) * res)
    wall = min(min(p[a] - origin[a], hi[a] - p[a]) for a in range(3))
    cl = 0.0 if blocked[c] else ((math.sqrt(d2[c]) - 0.5) * res if d2[c] != INF else INF)
    if min(cl - res, wall) >= keep and math.dist(p, gw) <= R:
        n += 1; pts.append(p)
vol = n * res ** 3
ball = 4 / 3 * math.pi * R ** 3
ext = [max(p[a] for p in pts) - min(p[a] for p in pts) for a in range(3)] if pts else [0, 0, 0]
print(f"cells with free radius >= {keep} m within {R} m of {gw}: {n} ({vol:.4f} m^3, extent "
      f"{ext[0]:.2f} x {ext[1]:.2f} x {ext[2]:.2f} m); share of the ball {vol/ball:.2e}; "
      f"P(one of 10000 draws lands) = {1-(1-vol/ball)**10000:.2f}")
