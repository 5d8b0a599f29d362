#!/usr/bin/env bash
# The sanitizer and fuzz jobs CI runs after the main suite (.ci/run), also runnable by hand.
# Usage: scripts/ci-sanitizers.sh [--fuzz-seconds N] [--skip asan|fuzz|tsan]...
#   1. asan: clang with ASan + UBSan (+ libFuzzer coverage) in build-fuzz, the Python package
#      included (its pytest files preload the ASan runtime into the interpreter); the ctest
#      labels unit, golden, process and python (tests/CMakeLists.txt: not the script pipelines,
#      the slow many-seed sweeps, lint or the toolchain checks), each fuzzer's seed corpus
#      replayed (fuzz.*.corpus, label unit) included
#   2. fuzz: each libFuzzer harness for N seconds (default 30) from its seed corpus, as many at
#      once as there are cores (scripts/fuzz.sh)
#   3. tsan: GCC with ThreadSanitizer in build-tsan; the sweep tests (a 2-thread sweep of all
#      three schemes, tests/tsan/sweep.yaml, among them) and the service tests
# Exits non-zero on the first failing job. Times per job are printed.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
jobs="${VMCS_JOBS:-$(nproc)}"
fuzz_seconds=30
skip=" "
while [[ $# -gt 0 ]]; do
  case "$1" in
    --fuzz-seconds) fuzz_seconds="$2"; shift 2 ;;
    --skip) skip+="$2 "; shift 2 ;;
    -h|--help) sed -n '2,11p' "$0"; exit 0 ;;
    *) echo "ci-sanitizers.sh: unknown argument '$1' (see --help)" >&2; exit 2 ;;
  esac
done
stamp() { echo "ci-sanitizers: $1 ($(( $(date +%s) - t0 )) s)"; }

if [[ "$skip" != *" asan "* ]]; then
  t0=$(date +%s)
  # Line tables only: a report still names file and line, and the build is about 10 % faster
  # than with full debug information (-g), its links smaller.
  cmake -S "$root" -B "$root/build-fuzz" -DCMAKE_CXX_COMPILER=clang++ -DVMCS_FUZZ=ON \
    -DVMCS_PYTHON_UNDER_SANITIZERS=ON -DCMAKE_BUILD_TYPE=RelWithDebInfo \
    "-DCMAKE_CXX_FLAGS_RELWITHDEBINFO=-O2 -gline-tables-only -DNDEBUG" >/dev/null
  cmake --build "$root/build-fuzz" -j "$jobs" >/dev/null
  # Label slow: the two many-seed sweeps over the shipped worlds (240 s and 155 s under ASan);
  # their code runs under ASan in the one-seed-per-world tests beside them.
  ctest --test-dir "$root/build-fuzz" --output-on-failure -j2 -L 'unit|golden|process|python'
  stamp "ASan+UBSan suite passed"
fi
if [[ "$skip" != *" fuzz "* ]]; then
  t0=$(date +%s)
  bash "$root/scripts/fuzz.sh" -t "$fuzz_seconds" -b "$root/build-fuzz"
  stamp "fuzzers ran ${fuzz_seconds} s each without a finding"
fi
if [[ "$skip" != *" tsan "* ]]; then
  t0=$(date +%s)
  cmake -S "$root" -B "$root/build-tsan" -DVMCS_SANITIZE=thread -DCMAKE_BUILD_TYPE=RelWithDebInfo \
    "-DCMAKE_CXX_FLAGS_RELWITHDEBINFO=-O2 -g1 -DNDEBUG" >/dev/null
  cmake --build "$root/build-tsan" -j "$jobs" --target test_experiments test_service >/dev/null
  export TSAN_OPTIONS="halt_on_error=1 second_deadlock_stack=1 suppressions=$root/tests/tsan.supp"
  # The sweeps at 1 and 2 threads, every scheme among them (tests/tsan/sweep.yaml: Sweep.Every
  # SchemeInOpenSpaceAndInAMapDoesNotDependOnThreads compares the two, clocks aside).
  "$root/build-tsan/bin/test_experiments" --gtest_filter='Sweep.*' --gtest_brief=1
  # The planning service: many connection threads, planning workers, mission runners.
  "$root/build-tsan/bin/test_service" --gtest_brief=1
  stamp "TSan found nothing in a parallel sweep"
fi
