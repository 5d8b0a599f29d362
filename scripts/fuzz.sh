#!/usr/bin/env bash
# Runs each libFuzzer harness (fuzz/) for a bounded time, starting from its seed corpus.
# Usage: scripts/fuzz.sh [-t SECONDS] [-b BUILD_DIR] [--update-corpus] [NAME...]
#   -t SECONDS        time per fuzzer (default 60)
#   -b BUILD_DIR      a build configured with -DCMAKE_CXX_COMPILER=clang++ -DVMCS_FUZZ=ON
#                     (default build-fuzz; built here if its fuzzers are missing)
#   --update-corpus   merge what the run found into fuzz/corpus/NAME (minimised by libFuzzer)
#   NAME...           map cloud scenario experiment recording results http (default: all)
# New inputs go to BUILD_DIR/fuzz-work/NAME (never into the tree unless --update-corpus);
# a finding is written to BUILD_DIR/fuzz-findings/NAME/ and the script exits 1.
# Prints one line per fuzzer: runs, coverage, seconds, and the result.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
seconds=60 build="$root/build-fuzz" update=0 names=()
while [[ $# -gt 0 ]]; do
  case "$1" in
    -t) seconds="$2"; shift 2 ;;
    -b) build="$(realpath -m "$2")"; shift 2 ;;
    --update-corpus) update=1; shift ;;
    -h|--help) sed -n '2,12p' "$0"; exit 0 ;;
    -*) echo "fuzz.sh: unknown option $1 (see --help)" >&2; exit 2 ;;
    *) names+=("$1"); shift ;;
  esac
done
[[ ${#names[@]} -gt 0 ]] || names=(map cloud scenario experiment recording results http)
if ! [[ "$seconds" =~ ^[0-9]+$ ]] || [[ "$seconds" -lt 1 ]]; then
  echo "fuzz.sh: -t: expected a whole number of seconds >= 1, got '$seconds'" >&2; exit 2
fi
for n in "${names[@]}"; do
  [[ -d "$root/fuzz/corpus/$n" ]] || { echo "fuzz.sh: no fuzzer '$n' (expected map, cloud, scenario, experiment, recording, results, http)" >&2; exit 2; }
done
if [[ ! -x "$build/bin/fuzz_${names[0]}" ]]; then
  cmake -S "$root" -B "$build" -DCMAKE_CXX_COMPILER=clang++ -DVMCS_FUZZ=ON -DCMAKE_BUILD_TYPE=RelWithDebInfo >/dev/null
  cmake --build "$build" -j "${VMCS_JOBS:-$(nproc)}" --target $(printf 'fuzz_%s ' "${names[@]}")
fi
export ASAN_OPTIONS="${ASAN_OPTIONS:-detect_leaks=1}"
export LSAN_OPTIONS="suppressions=$root/tests/lsan.supp"
export UBSAN_OPTIONS="print_stacktrace=1"
status=0
for n in "${names[@]}"; do
  work="$build/fuzz-work/$n" findings="$build/fuzz-findings/$n"
  mkdir -p "$work" "$findings"
  log="$build/fuzz-work/$n.log"
  set +e
  ( cd "$build/fuzz-work" && "$build/bin/fuzz_$n" "$work" "$root/fuzz/corpus/$n" -max_total_time="$seconds" \
      -timeout=60 -rss_limit_mb=4096 -print_final_stats=1 -artifact_prefix="$findings/" ) >"$log" 2>&1
  rc=$?
  set -e
  runs=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$log" | grep -o '[0-9]*$' || echo "?")
  cov=$(grep -o 'cov: [0-9]*' "$log" | tail -1 | grep -o '[0-9]*' || echo "?")
  if [[ $rc -eq 0 ]]; then
    echo "fuzz_$n: ${seconds} s, $runs runs, coverage $cov edges, no finding"
  else
    echo "fuzz_$n: FINDING after $runs runs (exit $rc): see $log and $findings/"
    grep -m3 -E "ERROR|SUMMARY|terminate|Assertion" "$log" || true
    status=1
  fi
  if [[ $update -eq 1 ]]; then
    "$build/bin/fuzz_$n" -merge=1 "$root/fuzz/corpus/$n" "$work" >/dev/null 2>&1 || true
  fi
done
exit $status
