#!/usr/bin/env bash
# CTest driver: records a short forest mission, writes its replay page and checks the page
# in headless Chromium (browser_test.mjs). Usage: run_browser_test.sh VMCS_EXE SOURCE_DIR SCRATCH_DIR
set -euo pipefail
vmcs="$1" src="$2" out="$3"
rm -rf "$out" && mkdir -p "$out"
"$vmcs" run "$src/maps/forest.yaml" --seed 2 --duration 15 --record -q -o "$out/run"
"$vmcs" replay "$out/run" -o "$out/replay.html"
node "$src/tests/apps/replay/browser_test.mjs" "$out/replay.html" "$out/replay.png"
