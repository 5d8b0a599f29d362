#!/usr/bin/env bash
# Reproduces the paper's evaluation (Fig. 8-12) under the defaults (the calibrated set,
# docs/calibration.md) and under the previous parameter set, runs the cluttered-world
# comparison, then plots and writes the verdicts. Usage:
#   scripts/reproduce.sh [--seeds N] [--hour-s S] [--hour-seeds K] [--out DIR] [--no-previous]
# Defaults: 30 seeds (the experiment files), 5 robustness runs of 3600 s (seeds 1001..),
# figures into docs/results/ and the report into docs/results.md. The previous set's
# robustness runs are cut to 600 s: its targets pile up and a full hour takes minutes.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
vmcs="$root/build/bin/vmcs"
py=/usr/bin/python3
# The analysis (vmcs.report, vmcs.calibration's check-disjoint behind scripts/plot_results.py
# and scripts/calibrate.py) is pure Python: the package from this source tree, no compiled
# extension needed (docs/python.md, "Analysis of results").
export PYTHONPATH="$root/python${PYTHONPATH:+:$PYTHONPATH}"
seeds=""; hour=3600; hour_seeds=5; out="$root/docs"; previous=1
while [ $# -gt 0 ]; do
  case "$1" in
    --seeds) seeds="$2"; shift 2;;
    --hour-s) hour="$2"; shift 2;;
    --hour-seeds) hour_seeds="$2"; shift 2;;
    --out) out="$2"; shift 2;;
    --no-previous) previous=0; shift;;
    *) echo "reproduce.sh: unknown argument $1 (expected --seeds N, --hour-s S, --hour-seeds K, --out DIR, --no-previous)" >&2; exit 2;;
  esac
done
[ -x "$vmcs" ] || { echo "reproduce.sh: build first (scripts/setup.sh)" >&2; exit 2; }
# Run a copy, so a rebuild while this runs cannot pull the binary from under it; the copy
# finds the renderer where the original would (share/vmcs beside its bin/).
bin_dir="$(mktemp -d)"
trap 'rm -rf "$bin_dir"' EXIT
cp "$vmcs" "$bin_dir/vmcs"
export VMCS_DATA_DIR="${VMCS_DATA_DIR:-$(dirname "$vmcs")/../share/vmcs}"
vmcs="$bin_dir/vmcs"
work="$out/results/data"
rm -rf "$work"; mkdir -p "$work"
start=$(date +%s)
jobs="${VMCS_JOBS:-$(nproc)}"

# One experiment file, optionally with fewer seeds and another base scenario, into DIR.
sweep() {  # sweep NAME DIR [BASE]
  local f="$1" dir="$2" base="${3:-}" exp="$root/docs/experiments/$1.yaml"
  mkdir -p "$dir"
  if [ -n "$seeds" ] || [ -n "$base" ]; then  # a copy beside the data, its paths made absolute
    sed -e "s|^base: \.\./|base: $root/docs/|" -e "s|\.\./\.\./maps/|$root/maps/|g" "$exp" > "$dir/$f.yaml"
    [ -n "$seeds" ] && sed -i "s/^seeds: .*/seeds: $seeds/" "$dir/$f.yaml"
    [ -n "$base" ] && sed -i "s|^base: .*|base: $base|" "$dir/$f.yaml"
    exp="$dir/$f.yaml"
  fi
  "$vmcs" sweep "$exp" -o "$dir/$f.jsonl" -q -j "$jobs" > /dev/null
}

# The robustness runs (Fig. 11-12): K seeds from 1001 on, two at a time.
hour_runs() {  # hour_runs DIR SECONDS [OVERLAY]
  local dir="$1" secs="$2" overlay="${3:-}"
  mkdir -p "$dir/fig11"
  local scen="$dir/robustness.yaml"
  sed "s/^  timeout_s: .*/  timeout_s: $secs/" "$root/docs/scenarios/robustness-1h.yaml" > "$scen"
  if [ -n "$overlay" ]; then  # the previous set's values over the robustness scenario
    "$py" - "$scen" "$overlay" <<'EOF'
import sys, yaml
scen, over = (yaml.safe_load(open(p)) for p in sys.argv[1:3])
keep = {"uvs": ["count"], "mission": ["schedule", "interval_s", "completion"], "time": ["timeout_s", "uv_sample_interval_s"]}
for sec, vals in over.items():
    if isinstance(vals, dict):
        for k, v in vals.items():
            if k not in keep.get(sec, []):
                scen.setdefault(sec, {})[k] = v
yaml.safe_dump(scen, open(sys.argv[1], "w"), sort_keys=False)
EOF
  fi
  seq 1001 $((1000 + hour_seeds)) | xargs -P "$jobs" -I{} "$vmcs" run "$scen" --seed {} -q -o "$dir/fig11/seed-{}"
}

paper="fig9 fig10a fig10b fig10c fig8"
echo "reproduce.sh: paper experiments (defaults)" >&2
for f in $paper; do sweep "$f" "$work"; done
# Fig. 5-8: one default run with UVs sampled every 10 ms.
"$vmcs" run -n 10 -m 5 --completion targets_empty -q -o "$work/fig8" "$root/docs/scenarios/default.yaml"
echo "reproduce.sh: $hour_seeds robustness runs of $hour s (defaults)" >&2
hour_runs "$work" "$hour"

if [ "$previous" = 1 ]; then
  prev="$root/docs/scenarios/previous-defaults.yaml"
  echo "reproduce.sh: paper experiments (previous parameter set, $prev)" >&2
  for f in $paper; do sweep "$f" "$work/previous" "$prev"; done
  hour_runs "$work/previous" "$(( hour < 600 ? hour : 600 ))" "$prev"
fi

echo "reproduce.sh: cluttered worlds" >&2
experiments="cluttered cluttered-planners cluttered-sensed cluttered-escape cluttered-escape-sensed links open-batch"
if [ -f "$root/../shared/maps/ecmrv4_withfree.ot" ]; then
  experiments="$experiments cluttered-real cluttered-escape-real cluttered-escape-sensed-real links-real"
else
  echo "reproduce.sh: ../shared/maps/ecmrv4_withfree.ot not found: skipping the real-map comparison" >&2
fi
for f in $experiments; do sweep "$f" "$work"; done
if [ -f "$root/../shared/maps/ecmrv4_withfree.ot" ]; then
  # A trap and its escape (docs/results.md): the real-map mission of seed 1 with plain VMCS,
  # whose UVs crowd round one target, and with vmcs-yield.
  for scheme in vmcs vmcs-yield; do
    "$vmcs" run "$root/maps/real-indoor.yaml" --seed 1 --scheme "$scheme" --completion targets_empty --record -q \
      -o "$work/trap-$scheme"
    "$vmcs" render "$work/trap-$scheme" --view top --trail 60 --width 1000 --height 820 \
      -o "$out/results/trap-$scheme.png" > /dev/null
  done
fi
echo "reproduce.sh: faults" >&2
for f in faults-failures faults-loss; do sweep "$f" "$work"; done
if [ -f "$root/../shared/maps/ecmrv4_withfree.ot" ]; then
  echo "reproduce.sh: maps as users bring them (the corpus, maps/corpus)" >&2
  "$py" "$root/scripts/make_corpus.py" "$root/maps/corpus" --vmcs "$vmcs" > /dev/null
  sweep corpus "$work"
else
  echo "reproduce.sh: ../shared/maps/ecmrv4_withfree.ot not found: skipping the corpus experiment (it names it)" >&2
fi

note=""
study="$root/docs/calibration/study.db"
if [ -f "$study" ] && [ -z "$seeds" ]; then  # the reported seeds must not be the calibration seeds
  note="$("$py" "$root/scripts/calibrate.py" check-disjoint "$work" --study "$study")"
  echo "reproduce.sh: $note" >&2
fi
"$py" "$root/scripts/plot_results.py" --data "$work" --out "$out" --wall-s $(( $(date +%s) - start )) --title-note "$note"
