# Counts what a sparse (VDB-like 8^3 / 128^3 block) layout of an OctoMap file would hold.
# Usage: python3 count_blocks.py MAP.bt|MAP.ot  (the table of design/issue-36-sparse-world.md, section 1)
import sys, struct, collections
sys.setrecursionlimit(100)
def parse(path):
    b = open(path,'rb').read()
    pos = 0; res=None; binary=None
    while True:
        nl = b.index(b'\n', pos); line = b[pos:nl].decode(errors='replace').strip(); pos = nl+1
        if binary is None: binary = 'binary' in line; continue
        if line.startswith('res'): res=float(line.split()[1])
        if line == 'data': break
    occ = collections.Counter(); free = collections.Counter()  # leaves by depth
    occ8=set(); occ128=set(); free8=set(); free128=set(); nocc=[0]; nfree=[0]
    def leaf(key, depth, isocc):
        size = 1 << (16-depth)
        (occ if isocc else free)[depth]+=1
        (nocc if isocc else nfree)[0] += size**3
        s8 = max(1, size//8); k8 = [k//8 for k in key]
        tgt8 = occ8 if isocc else free8; tgt128 = occ128 if isocc else free128
        if size >= 128:  # a tile at level 1 or above
            s128=size//128; k128=[k//128 for k in key]
            for i in range(s128):
                for j in range(s128):
                    for l in range(s128): tgt128.add((k128[0]+i,k128[1]+j,k128[2]+l))
            return
        for i in range(s8):
            for j in range(s8):
                for l in range(s8): tgt8.add((k8[0]+i,k8[1]+j,k8[2]+l))
        tgt128.add(tuple(k//128 for k in key))
    def childkey(key, depth, i):
        half = 1 << (15-depth)
        return (key[0]+(half if i&1 else 0), key[1]+(half if i&2 else 0), key[2]+(half if i&4 else 0))
    def bnode(key, depth):
        nonlocal pos
        c = b[pos] | (b[pos+1]<<8); pos += 2
        for i in range(8):
            b0 = (c >> (2*i)) & 1; b1 = (c >> (2*i+1)) & 1
            ck = childkey(key, depth, i)
            if b0 and not b1: leaf(ck, depth+1, False)
            elif b1 and not b0: leaf(ck, depth+1, True)
            elif b0 and b1: bnode(ck, depth+1)
    def fnode(key, depth, clampmax=None):
        nonlocal pos
        v = struct.unpack_from('<f', b, pos)[0]; ch = b[pos+4]; pos += 5
        if ch == 0: leaf(key, depth, v > 0.0); return
        for i in range(8):
            if (ch >> i) & 1: fnode(childkey(key, depth, i), depth+1)
    if binary: bnode((0,0,0), 0)
    else:
        # .ot: after 'data' the node stream of an OcTree
        fnode((0,0,0), 0)
    return res, nocc[0], nfree[0], occ8, free8, occ128, free128, occ, free
for p in sys.argv[1:]:
    res, no, nf, o8, f8, o128, f128, occ, free = parse(p)
    print(f"{p}: res {res} m; occupied cells {no}, free cells {nf}; "
          f"8^3 blocks with occupied {len(o8)}, with free voxels {len(f8)}, free 128^3 tiles/nodes {len(f128)}, "
          f"128^3 nodes touched by occupied {len(o128)}; occupied leaves by depth {dict(sorted(occ.items()))}")
