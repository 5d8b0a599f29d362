"""The issue's points-only pillar hall (vmcs.corpus.pillars: the one definition), written as pillars.pcd.

    PYTHONPATH=../../python python3 pillars.py && vmcs map convert pillars.pcd -o pillars.bt --resolution 0.1
"""
from vmcs.corpus import pillars, write_pcd

if __name__ == "__main__":
    pts = pillars()
    write_pcd("pillars.pcd", pts)
    print(f"pillars.pcd: {len(pts)} points, no viewpoint")
