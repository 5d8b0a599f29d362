#!/bin/bash
# Reproduces every failure of issue 34 with the prebuilt binary (one vmcs process at a time).
# Usage: bash repro.sh [VMCS] > repro.log 2>&1
B=${1:-/tmp/i34-bin/vmcs}
cd "$(dirname "$0")"
R=/work/shared/maps/ecmrv4_withfree.ot
run() { echo "\$ vmcs $*"; "$B" "$@" 2>&1 | grep -v "^  \(stalled\|simulated\|outputs\|min UV-UV\)"; echo "[exit ${PIPESTATUS[0]}]"; }
(mkdir -p maps && cd maps && export PYTHONPATH="$PWD/../../../python" &&
  python3 ../corridor.py && python3 ../pillars.py && python3 ../single_scan.py) >/dev/null
run map convert maps/corridor.pcd -o maps/corridor.bt --resolution 0.08 --sensor-origin -4,-3.2,0.2
run map convert maps/pillars.pcd -o maps/pillars.bt --resolution 0.1
run map convert maps/scan.pcd -o maps/scan.bt --resolution 0.1 --sensor-origin 0,0,1.8
for m in corridor pillars scan; do run map info maps/$m.bt; done
echo "### corridor"
for n in 1 2 5 10; do run run --map maps/corridor.bt -n $n -q -o runs/r; done
run run --map maps/corridor.bt -n 1 --seed 3 --unknown free -q -o runs/r
for u in occupied free; do echo -n "n=1 --unknown $u: placed for seeds"; for s in $(seq 1 12); do "$B" run --map maps/corridor.bt -n 1 --seed $s --unknown $u -d 3 -q -o runs/r 2>/dev/null && echo -n " $s"; done; echo " (of 1..12)"; done
run run --map maps/corridor.bt -n 1 -o runs/r
"$B" scenario --map maps/corridor.bt > runs/corridor-fitted.yaml; echo "[vmcs scenario --map maps/corridor.bt: exit $?]"
run run runs/corridor-fitted.yaml -q -o runs/r
"$B" scenario --map maps/corridor.bt > corridor-fitted-here.yaml; echo "[the same saved in the working directory]"
run run corridor-fitted-here.yaml -q -o runs/r; rm -f corridor-fitted-here.yaml
echo "### pillars (points only)"
run run --map maps/pillars.bt -o runs/r
run run --map maps/pillars.bt --unknown free -o runs/r
echo "### single scan"
for n in 1 3 10; do run run --map maps/scan.bt -n $n -q -o runs/r; done
run run --map maps/scan.bt -n 1 --seed 3 -q -o runs/r
echo "### README example"
run run --map $R -o runs/r
echo "### README example, one value changed at a time"
for extra in "uvs: {max_speed_mps: 7}" "uvs: {body_radius_m: 0.27}" "vmcs: {collision_range_m: 2.65}"; do
  printf "world: {map: $R}\n$extra\n" > runs/one.yaml; echo "[$extra]"; run run runs/one.yaml -q -o runs/r
  python3 -c "import json; s=json.load(open('runs/r/summary.json')); print('collisions', s['collisions'], 'min clearance', round(s['min_obstacle_clearance_m'], 3))"
done
echo "### the prototype's fitted values, set by hand (fitted/*.yaml)"
for f in ecmrv4 corridor pillars-free corridor-gm; do run run fitted/$f.yaml -o runs/r; done
echo "### plan ends"
for f in "-4,-3.2,0.2" "-4,-2.65,0.2" "-4,0,0.2" "-4,-3.2,1.3"; do run plan --map maps/corridor.bt --from $f --to 4,-3.2,0.2 --radius 0.2 --time 0.5; done
run plan --map maps/corridor.bt --from -4,-3.2,0.2 --to 4,-3.2,0.2 --time 0.5
