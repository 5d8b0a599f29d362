#!/usr/bin/env bash
# Reproduces the paper's evaluation (Fig. 8-12): runs the sweeps and the single runs,
# then plots and writes the verdicts. Usage:
#   scripts/reproduce.sh [--seeds N] [--hour-s S] [--out DIR]
# Defaults: 30 seeds (the experiment files), the full 3600 s robustness run,
# figures into docs/results/ and the report into docs/results.md.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
vmcs="$root/build/bin/vmcs"
seeds=""; hour=3600; out="$root/docs"
while [ $# -gt 0 ]; do
  case "$1" in
    --seeds) seeds="$2"; shift 2;;
    --hour-s) hour="$2"; shift 2;;
    --out) out="$2"; shift 2;;
    *) echo "reproduce.sh: unknown argument $1 (expected --seeds N, --hour-s S, --out DIR)" >&2; exit 2;;
  esac
done
[ -x "$vmcs" ] || { echo "reproduce.sh: build first (scripts/setup.sh)" >&2; exit 2; }
work="$out/results/data"
rm -rf "$work"; mkdir -p "$work"
start=$(date +%s)
experiments="fig9 fig10a fig10b fig10c cluttered cluttered-planners"
if [ -f "$root/../shared/maps/ecmrv4_withfree.ot" ]; then
  experiments="$experiments cluttered-real"
else
  echo "reproduce.sh: ../shared/maps/ecmrv4_withfree.ot not found: skipping the real-map comparison" >&2
fi
for f in $experiments; do
  exp="$root/docs/experiments/$f.yaml"
  if [ -n "$seeds" ]; then  # a reduced copy beside the data, its base made absolute
    sed -e "s/^seeds: .*/seeds: $seeds/" -e "s|^base: \.\./|base: $root/docs/|" -e "s|\.\./\.\./maps/|$root/maps/|g" "$exp" > "$work/$f.yaml"
    exp="$work/$f.yaml"
  fi
  "$vmcs" sweep "$exp" -o "$work/$f.jsonl" -q
done
# Fig. 5-8: one default run with UVs sampled every 10 ms; Fig. 11-12: the robustness run.
"$vmcs" run -n 10 -m 5 --completion targets_empty -q -o "$work/fig8" \
  "$root/docs/scenarios/default.yaml"
sed "s/^  timeout_s: .*/  timeout_s: $hour/" "$root/docs/scenarios/robustness-1h.yaml" > "$work/robustness.yaml"
"$vmcs" run "$work/robustness.yaml" -q -o "$work/fig11"
/usr/bin/python3 "$root/scripts/plot_results.py" --data "$work" --out "$out" --wall-s $(( $(date +%s) - start ))
