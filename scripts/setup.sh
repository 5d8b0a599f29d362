#!/usr/bin/env bash
# Installs dependencies, configures and builds vmcs into ./build (Release).
# Usage: scripts/setup.sh [extra cmake args...]
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
bash "$root/scripts/install-deps.sh"
jobs="${VMCS_JOBS:-$(nproc)}"
# Warnings are errors on the supported toolchain (Debian 12's GCC); pass
# -DVMCS_WARNINGS_AS_ERRORS=OFF to build with another compiler that warns more.
cmake -S "$root" -B "$root/build" -DCMAKE_BUILD_TYPE=Release -DVMCS_WARNINGS_AS_ERRORS=ON "$@"
cmake --build "$root/build" -j "$jobs"
