"""The issue's narrow corridor (vmcs.corpus.corridor: the one definition), written as corridor.pcd.

    PYTHONPATH=../../python python3 corridor.py && vmcs map convert corridor.pcd -o corridor.bt \\
        --resolution 0.08 --sensor-origin -4,-3.2,0.2
"""
from vmcs.corpus import CORRIDOR_ORIGIN, corridor, write_pcd

if __name__ == "__main__":
    pts = corridor()
    write_pcd("corridor.pcd", pts, viewpoint=CORRIDOR_ORIGIN)
    print(f"corridor.pcd: {len(pts)} points, scanner at {CORRIDOR_ORIGIN}")
