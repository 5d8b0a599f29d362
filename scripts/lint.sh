#!/usr/bin/env bash
# Style and static analysis of vmcs's own C++ (never dependencies).
#   scripts/lint.sh format [--fix]   clang-format (.clang-format): report, or rewrite in place
#   scripts/lint.sh tidy [BUILD]     clang-tidy (.clang-tidy) over the library and app sources,
#                                    using BUILD/compile_commands.json (default: build)
# Exit 0 when clean, 1 with the findings listed, 2 on bad usage.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"
sources() { git ls-files "$@" | grep -v node_modules; }
case "${1:-}" in
  format)
    if [[ "${2:-}" == "--fix" ]]; then
      sources '*.cpp' '*.hpp' | xargs clang-format -i --style=file
    else
      sources '*.cpp' '*.hpp' | xargs clang-format --dry-run --Werror --style=file
      echo "lint format: $(sources '*.cpp' '*.hpp' | wc -l) files formatted as .clang-format says"
    fi
    ;;
  tidy)
    build="${2:-build}"
    if [[ ! -f "$build/compile_commands.json" ]]; then
      echo "lint tidy: $build/compile_commands.json: not found (configure vmcs into $build first)" >&2
      exit 2
    fi
    mapfile -t files < <(sources 'mapping/src/*.cpp' 'swarm/src/*.cpp' 'baselines/src/*.cpp' 'experiments/src/*.cpp' 'service/src/*.cpp' 'apps/vmcs/*.cpp' 'python/src/*.cpp')
    # GCC-only flags in the database (LTO) mean nothing to clang.
    run-clang-tidy -quiet -p "$build" -j "${VMCS_JOBS:-$(nproc)}" \
      -extra-arg=-Wno-ignored-optimization-argument -extra-arg=-Wno-unknown-warning-option \
      "${files[@]/#/$root/}" > "$build/clang-tidy.log" 2>&1 || {
      grep -E "(warning|error):" "$build/clang-tidy.log" | sort -u
      echo "lint tidy: findings above (full log: $build/clang-tidy.log)" >&2
      exit 1
    }
    echo "lint tidy: ${#files[@]} files clean under .clang-tidy"
    ;;
  *)
    echo "usage: scripts/lint.sh format [--fix] | tidy [BUILD_DIR]" >&2
    exit 2
    ;;
esac
