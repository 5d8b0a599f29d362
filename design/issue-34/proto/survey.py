#!/usr/bin/python3
"""Prototype of the proposed fit (design.md section 4), stdlib only, on the same grid the C++
builds: cells over the map's known bounds at its resolution, blocked = occupied (+ unknown under
--unknown occupied), rho = free radius at a cell centre = min(clearance - res, distance to the
box walls) exactly as swarm/mission/src/fit.cpp's survey. Then:
  components: 6-connected free (not blocking) cells; the largest is the gateway's
  kappa(r): share of that component's cells a body of radius r can cover from the seed
            (cells within r + res of the cells with rho >= r 6-connected to the seed)
  r10:      largest r with kappa(r) >= 0.9 (the passage radius at the 10th percentile)
and the fitted values of design.md with their reasons.
Usage: survey.py MAP [--unknown occupied|free] [--coarsen K] [-n UVS]"""
import argparse
import math
import sys
import time
from collections import deque

from octomap_read import read_leaves

INF = float("inf")


def build_grid(path, unknown_occupied, coarsen):
    res, leaves = read_leaves(path)
    lo = [min(l[a] for l in leaves) for a in range(3)]
    hi = [max(l[a] + l[3] for l in leaves) for a in range(3)]
    n = [hi[a] - lo[a] for a in range(3)]
    nx, ny, nz = n
    cell = bytearray([2]) * (nx * ny * nz)  # 2 unknown
    for x, y, z, s, st in leaves:
        for k in range(z - lo[2], z - lo[2] + s):
            for j in range(y - lo[1], y - lo[1] + s):
                base = (k * ny + j) * nx
                for i in range(x - lo[0], x - lo[0] + s):
                    cell[base + i] = st
    origin = [(lo[a] - 32768) * res for a in range(3)]
    blocked = bytearray(1 if (c == 1 or (c == 2 and unknown_occupied)) else 0 for c in cell)
    if coarsen > 1:  # a coarse cell blocks if any of its fine cells does (conservative)
        c = coarsen
        mx, my, mz = -(-nx // c), -(-ny // c), -(-nz // c)
        b2 = bytearray(mx * my * mz)
        for k in range(nz):
            for j in range(ny):
                base = (k * ny + j) * nx
                cb = ((k // c) * my + j // c) * mx
                for i in range(nx):
                    if blocked[base + i]:
                        b2[cb + i // c] = 1
        blocked, nx, ny, nz, res = b2, mx, my, mz, res * c
    stats = {"occupied": sum(1 for c in cell if c == 1), "free": sum(1 for c in cell if c == 0),
             "unknown": sum(1 for c in cell if c == 2), "cells": len(cell)}
    return res, origin, (nx, ny, nz), blocked, stats


def edt1d(f, n):
    """Felzenszwalb-Huttenlocher: squared distance transform of f (0 / INF / values) along a line."""
    d = [INF] * n
    v = [0] * n
    z = [0.0] * (n + 1)
    k = -1
    for q in range(n):
        if f[q] == INF:
            continue
        if k < 0:
            k = 0
            v[0] = q
            z[0] = -INF
            z[1] = INF
            continue
        while True:
            p = v[k]
            s = ((f[q] + q * q) - (f[p] + p * p)) / (2.0 * (q - p))
            if s <= z[k]:
                k -= 1
                if k < 0:
                    k = 0
                    v[0] = q
                    z[0] = -INF
                    z[1] = INF
                    break
                continue
            k += 1
            v[k] = q
            z[k] = s
            z[k + 1] = INF
            break
    if k < 0:
        return d
    k = 0
    for q in range(n):
        while z[k + 1] < q:
            k += 1
        p = v[k]
        d[q] = (q - p) * (q - p) + f[p]
    return d


def edt(sites, dims):
    """Squared centre distance (cells) from every cell to the nearest cell where sites[c] is true."""
    nx, ny, nz = dims
    g = [0.0 if s else INF for s in sites]
    strides = (1, nx, nx * ny)
    for axis in range(3):
        n = dims[axis]
        st = strides[axis]
        others = [a for a in range(3) if a != axis]
        for u in range(dims[others[0]]):
            for w in range(dims[others[1]]):
                base = u * strides[others[0]] + w * strides[others[1]]
                idx = range(base, base + n * st, st)
                f = [g[c] for c in idx]
                if all(x == INF for x in f):
                    continue
                d = edt1d(f, n)
                for q, c in enumerate(idx):
                    g[c] = d[q]
    return g


def flood(mask, seed, dims):
    nx, ny, nz = dims
    seen = bytearray(len(mask))
    if not mask[seed]:
        return seen, 0
    seen[seed] = 1
    dq = deque([seed])
    count = 1
    while dq:
        c = dq.popleft()
        i = c % nx
        j = (c // nx) % ny
        k = c // (nx * ny)
        for nb, ok in ((c - 1, i > 0), (c + 1, i < nx - 1), (c - nx, j > 0), (c + nx, j < ny - 1),
                       (c - nx * ny, k > 0), (c + nx * ny, k < nz - 1)):
            if ok and mask[nb] and not seen[nb]:
                seen[nb] = 1
                count += 1
                dq.append(nb)
    return seen, count


def percentile(vals, q):
    if not vals:
        return float("nan")
    s = sorted(vals)
    return s[min(len(s) - 1, int(q * (len(s) - 1) + 0.5))]


def nice_down(v, step):
    return math.floor(v / step + 1e-9) * step


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("map")
    ap.add_argument("--unknown", default="occupied")
    ap.add_argument("--coarsen", type=int, default=1)
    ap.add_argument("-n", type=int, default=10)
    a = ap.parse_args()
    t0 = time.time()
    res, origin, dims, blocked, st = build_grid(a.map, a.unknown == "occupied", a.coarsen)
    nx, ny, nz = dims
    N = nx * ny * nz
    box_lo = origin
    box_hi = [origin[0] + nx * res, origin[1] + ny * res, origin[2] + nz * res]
    print(f"{a.map} (unknown = {a.unknown}): grid {nx} x {ny} x {nz} at {res:g} m; "
          f"{100*st['occupied']/st['cells']:.1f}% occupied, {100*st['free']/st['cells']:.1f}% free, "
          f"{100*st['unknown']/st['cells']:.1f}% unknown")
    if not any(b == 0 for b in blocked):
        pol = "occupied" if a.unknown == "occupied" else "free"
        print(f"  NO FREE SPACE: every cell is occupied or unknown (unknown = {pol}) -> one-line refusal")
        return
    d2 = edt(blocked, dims)
    rho = [0.0] * N
    for c in range(N):
        i, j, k = c % nx, (c // nx) % ny, c // (nx * ny)
        p = (origin[0] + (i + .5) * res, origin[1] + (j + .5) * res, origin[2] + (k + .5) * res)
        wall = min(p[0] - box_lo[0], p[1] - box_lo[1], p[2] - box_lo[2],
                   box_hi[0] - p[0], box_hi[1] - p[1], box_hi[2] - p[2])
        cl = 0.0 if blocked[c] else ((math.sqrt(d2[c]) - 0.5) * res if d2[c] != INF else INF)
        rho[c] = min(cl - res, wall)
    widest = max(rho)
    # components of rho >= 0, largest first
    mask = bytearray(1 if not b else 0 for b in blocked)  # every free cell
    label = bytearray(N)
    comps = []
    for c in range(N):
        if mask[c] and not label[c]:
            seen, cnt = flood(mask, c, dims)
            for x in range(N):
                if seen[x]:
                    label[x] = 1
            comps.append((cnt, c, seen))
            if len(comps) > 50000:
                break
    comps.sort(key=lambda t: -t[0])
    cnt0, _, comp = comps[0]
    cells = [c for c in range(N) if comp[c]]
    seed = max(cells, key=lambda c: rho[c])
    vol0 = cnt0 * res ** 3
    print(f"  widest free radius {widest:.3f} m (today's fit: the only number it uses); "
          f"{len(comps)} free components, the largest {vol0:.1f} m^3 ({cnt0} cells), "
          f"next {comps[1][0]*res**3 if len(comps) > 1 else 0:.1f} m^3")

    def coverage(r):
        m = bytearray(1 if (comp[c] and rho[c] >= r) else 0 for c in range(N))
        reach, cnt = flood(m, seed, dims)
        if cnt == 0:
            return 0.0, 0, reach
        dd = edt(reach, dims)
        lim = (r / res + 1.0) ** 2 + 1e-9  # the body reaches r from its centre, and rho kept res in hand
        cov = sum(1 for c in cells if dd[c] <= lim)
        return cov / cnt0, cnt, reach

    # r10: largest r (res/4 steps) with kappa >= 0.9, by bisection on [0, widest]
    lo_r, hi_r = 0.0, widest
    for _ in range(7):
        mid = 0.5 * (lo_r + hi_r)
        if coverage(mid)[0] >= 0.9:
            lo_r = mid
        else:
            hi_r = mid
    r10 = lo_r
    kap = {r: coverage(r)[:2] for r in (0.1, 0.2, 0.3, 0.5)}
    print("  kappa(r) (share of the component a body of radius r sweeps from the gateway; where its centre can be): " +
          ", ".join(f"{r:g} m {100*k:.0f}% ({n*res**3:.2f} m^3)" for r, (k, n) in kap.items()) + f"; r10 = {r10:.3f} m")
    # fitted values (design.md 4.3), defaults as in swarm/core/include/vmcs/swarm/scenario.hpp
    D = dict(body=0.5, pc=1.0, vmax=20.0, spacing=1.0, start=13.1, dc=16.2, dn=30.0, dm=60.3, pick=11.7,
             station=6.75, to=0.3, dt=0.01)
    body = min(D["body"], nice_down(0.5 * r10, 0.01))
    if body < max(0.02, 0.25 * res):
        print(f"  NO USABLE FREE SPACE: passages of r10 = {r10:.3f} m leave a body of {body:.3f} m -> one-line refusal")
        return
    _, ncr, reach = coverage(body)
    rhos_r = [rho[c] for c in range(N) if reach[c]]
    med = percentile(rhos_r, 0.5)
    keep = max(body, min(body + D["pc"], med))
    pc = nice_down(keep - body, 0.05)
    keep = body + pc
    spacing = min(D["spacing"], nice_down(2.5 * body, 0.01))
    pts = [c for c in range(N) if reach[c] and rho[c] >= keep]
    ext = [[INF, -INF] for _ in range(3)]
    for c in (c for c in range(N) if reach[c]):
        ijk = (c % nx, (c // nx) % ny, c // (nx * ny))
        for ax in range(3):
            ext[ax][0] = min(ext[ax][0], ijk[ax])
            ext[ax][1] = max(ext[ax][1], ijk[ax] + 1)
    L = max((e[1] - e[0]) * res for e in ext)
    k = min(1.0, L / 100.0)
    dc = min(D["dc"], max(nice_down(k * D["dc"], 0.05), 2 * spacing))
    dn = min(D["dn"], max(nice_down(k * D["dn"], 0.05), 2 * dc))
    dm = min(D["dm"], max(nice_down(k * D["dm"], 0.05), L))
    pick = min(D["pick"], max(nice_down(k * D["pick"], 0.05), spacing))
    station = min(D["station"], max(nice_down(k * D["station"], 0.05), spacing))
    v_step = 0.25 * (r10 - body) / D["dt"]
    v_hor = (dc - body) / D["to"]
    vmax = min(D["vmax"], nice_down(min(v_step, v_hor), 0.5 if min(v_step, v_hor) >= 1 else 0.1))
    # starts: placement cells nearest the seed until they hold n UVs at 0.25 / spacing^3
    def dist(c):
        i, j, kk = c % nx - seed % nx, (c // nx) % ny - (seed // nx) % ny, c // (nx * ny) - seed // (nx * ny)
        return math.sqrt(i * i + j * j + kk * kk) * res
    ds = sorted(dist(c) for c in pts)
    need = a.n * spacing ** 3 / 0.25 / res ** 3
    cap = int(0.25 * len(pts) * res ** 3 / spacing ** 3)
    if len(ds) >= need:
        start = min(D["start"], max(nice_down(k * D["start"], 0.05), ds[int(need) - 1] + spacing))
    else:
        start = min(D["start"], ds[-1] + spacing if ds else 0)
    n = min(a.n, max(cap, 0))
    print(f"  component reachable by the body: {ncr*res**3:.1f} m^3, extent {L:.1f} m (k = {k:.2f}); "
          f"median free radius there {med:.2f} m; placement cells {len(pts)*res**3:.2f} m^3 -> room for {cap} UVs")
    print(f"  fit: body {body:g} (default 0.5), placement clearance {pc:g} (1), start spacing {spacing:g} (1), "
          f"V_max {vmax:g} (20; step {v_step:.1f}, horizon {v_hor:.1f}), D_c {dc:g} (16.2), D_n {dn:g} (30), "
          f"D_m {dm:g} (60.3), pickup {pick:g} (11.7), station {station:g} (6.75), start radius {start:g} (13.1), "
          f"UVs {n} of {a.n}  [{time.time()-t0:.0f} s]")


if __name__ == "__main__":
    main()
