"""Minimal OctoMap readers (stdlib only) for the prototype: .bt (binary: 2 bits per child,
01 occupied leaf, 10 free leaf, 11 inner) and .ot (full: float log-odds + child byte per node,
pre-order). Yields leaves as (key_lo_x, key_lo_y, key_lo_z, size_in_cells, state) with state
1 occupied, 0 free; keys are OctoMap's 16-bit keys (cell k spans [(k-32768) res, (k-32767) res))."""
import struct


def _header(data):
    pos = 0
    res = None
    binary = data.startswith(b"# Octomap OcTree binary file")
    while True:
        nl = data.index(b"\n", pos)
        line = data[pos:nl].decode(errors="replace").strip()
        pos = nl + 1
        if not line or line.startswith("#"):
            continue
        key = line.split()[0]
        if key == "res":
            res = float(line.split()[1])
        if key == "data":
            return binary, res, pos


def read_leaves(path):
    data = open(path, "rb").read()
    binary, res, pos = _header(data)
    leaves = []
    if binary:
        # iterative: stack of (lo key, size, child-flags-to-read)
        def node(lo, size, p):
            c14, c58 = data[p], data[p + 1]
            p += 2
            half = size // 2
            inner = []
            for i in range(8):
                c = c14 if i < 4 else c58
                j = i if i < 4 else i - 4
                b0, b1 = (c >> (2 * j)) & 1, (c >> (2 * j + 1)) & 1
                clo = (lo[0] + (half if i & 1 else 0), lo[1] + (half if i & 2 else 0), lo[2] + (half if i & 4 else 0))
                if b0 and not b1:
                    leaves.append((*clo, half, 0))
                elif b1 and not b0:
                    leaves.append((*clo, half, 1))
                elif b0 and b1:
                    inner.append(clo)
            for clo in inner:
                p = node(clo, half, p)
            return p
        import sys
        sys.setrecursionlimit(100)
        node((0, 0, 0), 65536, pos)
    else:
        def node(lo, size, p):
            (v,) = struct.unpack_from("<f", data, p)
            ch = data[p + 4]
            p += 5
            if ch == 0:
                leaves.append((*lo, size, 1 if v >= 0.0 else 0))
                return p
            half = size // 2
            for i in range(8):
                if (ch >> i) & 1:
                    clo = (lo[0] + (half if i & 1 else 0), lo[1] + (half if i & 2 else 0), lo[2] + (half if i & 4 else 0))
                    p = node(clo, half, p)
            return p
        node((0, 0, 0), 65536, pos)
    return res, leaves
