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
# One fuzzer: its result line in fuzz-work/NAME.result, exit 1 on a finding. Fuzzers are
# single-threaded, so as many run at once as there are cores (VMCS_JOBS): each still gets
# its whole -t seconds of one core.
fuzz_one() {
  local n="$1" work="$build/fuzz-work/$1" findings="$build/fuzz-findings/$1" log="$build/fuzz-work/$1.log" rc runs cov
  mkdir -p "$work" "$findings"
  set +e
  ( cd "$build/fuzz-work" && "$build/bin/fuzz_$n" "$work" "$root/fuzz/corpus/$n" -max_total_time="$seconds" \
      -timeout=60 -rss_limit_mb=4096 -print_final_stats=1 -artifact_prefix="$findings/" ) >"$log" 2>&1
  rc=$?
  set -e
  runs=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$log" | grep -o '[0-9]*$' || echo "?")
  cov=$(grep -o 'cov: [0-9]*' "$log" | tail -1 | grep -o '[0-9]*' || echo "?")
  if [[ $rc -eq 0 ]]; then
    echo "fuzz_$n: ${seconds} s, $runs runs, coverage $cov edges, no finding" >"$build/fuzz-work/$n.result"
  else
    { echo "fuzz_$n: FINDING after $runs runs (exit $rc): see $log and $findings/"
      grep -m3 -E "ERROR|SUMMARY|terminate|Assertion" "$log" || true; } >"$build/fuzz-work/$n.result"
  fi
  if [[ $update -eq 1 ]]; then
    "$build/bin/fuzz_$n" -merge=1 "$root/fuzz/corpus/$n" "$work" >/dev/null 2>&1 || true
  fi
  [[ $rc -eq 0 ]]
}
mkdir -p "$build/fuzz-work"
parallel="${VMCS_JOBS:-$(nproc)}"
for n in "${names[@]}"; do rm -f "$build/fuzz-work/$n.result"; done
for n in "${names[@]}"; do
  while [[ $(jobs -rp | wc -l) -ge $parallel ]]; do wait -n || true; done
  fuzz_one "$n" &
done
wait
status=0
for n in "${names[@]}"; do
  if [[ -f "$build/fuzz-work/$n.result" ]]; then cat "$build/fuzz-work/$n.result"; else echo "fuzz_$n: did not report"; fi
  grep -q "no finding$" "$build/fuzz-work/$n.result" 2>/dev/null || status=1
done
exit $status
