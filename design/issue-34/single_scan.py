"""The issue's single lidar scan (vmcs.corpus.single_scan: the one definition), written as scan.pcd.

    PYTHONPATH=../../python python3 single_scan.py && vmcs map convert scan.pcd -o scan.bt --resolution 0.1 \\
        --sensor-origin 0,0,1.8
"""
from vmcs.corpus import SCAN_ORIGIN, single_scan, write_pcd

if __name__ == "__main__":
    pts = single_scan()
    write_pcd("scan.pcd", pts, viewpoint=SCAN_ORIGIN)
    print(f"scan.pcd: {len(pts)} points, sensor at {SCAN_ORIGIN}")
