#!/usr/bin/env bash
# Style and static analysis of vmcs's own C++ (never dependencies).
#   scripts/lint.sh format [--fix]   clang-format (.clang-format): report, or rewrite in place
#   scripts/lint.sh tidy [BUILD]     clang-tidy (.clang-tidy) over the library and app sources,
#                                    using BUILD/compile_commands.json (default: build)
#   scripts/lint.sh tidy --changed[=REF] [BUILD]
#                                    the same over the sources changed since REF (default HEAD:
#                                    uncommitted and untracked files), and those that include a
#                                    changed header directly: the inner loop's tidy
# Exit 0 when clean, 1 with the findings listed, 2 on bad usage.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"
sources() { git ls-files --cached --others --exclude-standard "$@" | grep -v node_modules; }  # new files too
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
    changed=""
    if [[ "${2:-}" == --changed* ]]; then
      changed="${2#--changed}"
      changed="${changed#=}"
      changed="${changed:-HEAD}"
      shift
    fi
    build="${2:-build}"
    if [[ ! -f "$build/compile_commands.json" ]]; then
      echo "lint tidy: $build/compile_commands.json: not found (configure vmcs into $build first)" >&2
      exit 2
    fi
    mapfile -t files < <(sources 'mapping/src/*.cpp' 'swarm/*/src/*.cpp' 'baselines/src/*.cpp' 'experiments/src/*.cpp' 'service/src/*.cpp' 'apps/vmcs/*.cpp' 'python/src/*.cpp')
    if [[ -n "$changed" ]]; then
      if ! git rev-parse --verify -q "$changed^{commit}" > /dev/null; then
        echo "lint tidy: --changed=$changed: not a commit (expected a branch, tag or commit id)" >&2
        exit 2
      fi
      mapfile -t touched < <({ git diff --name-only "$changed" --; git ls-files --others --exclude-standard; } | sort -u)
      declare -A pick=()
      for t in "${touched[@]}"; do
        for f in "${files[@]}"; do
          if [[ "$t" == "$f" ]]; then
            pick["$f"]=1
          elif [[ "$t" == *.hpp && -f "$t" ]]; then
            # A public header is included as vmcs/<module>/<name>.hpp, a local one by its name.
            inc="${t#*/include/}"
            [[ "$inc" == "$t" ]] && inc="$(basename "$t")"
            grep -qF "#include \"$inc\"" "$f" && pick["$f"]=1
          fi
        done
      done
      files=("${!pick[@]}")
      if ((${#files[@]} == 0)); then
        echo "lint tidy: no source changed since $changed"
        exit 0
      fi
    fi
    # GCC-only flags in the database (LTO) mean nothing to clang.
    run-clang-tidy -quiet -p "$build" -j "${VMCS_JOBS:-$(nproc)}" \
      -extra-arg=-Wno-ignored-optimization-argument -extra-arg=-Wno-unknown-warning-option \
      "${files[@]/#/$root/}" > "$build/clang-tidy.log" 2>&1 || {
      grep -E "(warning|error):" "$build/clang-tidy.log" | sort -u
      echo "lint tidy: findings above (full log: $build/clang-tidy.log)" >&2
      exit 1
    }
    echo "lint tidy: ${#files[@]} files clean under .clang-tidy${changed:+ (changed since $changed)}"
    ;;
  *)
    echo "usage: scripts/lint.sh format [--fix] | tidy [--changed[=REF]] [BUILD_DIR]" >&2
    exit 2
    ;;
esac
