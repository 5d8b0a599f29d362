#!/usr/bin/env bash
# Installs the Debian packages listed in scripts/deps-debian.txt (the only list), then the
# replay viewer's npm packages exactly as pinned in apps/replay/package-lock.json (npm ci).
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
root="$(cd "$here/.." && pwd)"
mapfile -t pkgs < <(grep -Ev '^\s*(#|$)' "$here/deps-debian.txt")
sudo_cmd=()
if [ "$(id -u)" -ne 0 ]; then
  command -v sudo >/dev/null 2>&1 || { echo "install-deps: run as root or install sudo" >&2; exit 2; }
  sudo_cmd=(sudo)
fi
missing=()
for p in "${pkgs[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
# Debian's own nodejs ships npm as a separate package (NodeSource's nodejs bundles it).
if ! command -v npm >/dev/null 2>&1 && ! dpkg-query -W -f='${Status}' nodejs 2>/dev/null | grep -q "install ok installed"; then
  missing+=(npm)
fi
if [ "${#missing[@]}" -eq 0 ]; then
  echo "install-deps: all ${#pkgs[@]} Debian packages already installed"
else
  echo "install-deps: installing ${missing[*]}"
  export DEBIAN_FRONTEND=noninteractive
  "${sudo_cmd[@]}" apt-get update -qq
  "${sudo_cmd[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi
if ! command -v npm >/dev/null 2>&1; then
  export DEBIAN_FRONTEND=noninteractive
  "${sudo_cmd[@]}" apt-get install -y -qq --no-install-recommends npm
fi

replay="$root/apps/replay"
if [ -f "$replay/node_modules/.package-lock.json" ] && [ "$replay/node_modules/.package-lock.json" -nt "$replay/package-lock.json" ]; then
  echo "install-deps: npm packages of apps/replay already installed"
else
  echo "install-deps: npm ci in apps/replay (three.js, esbuild, playwright-core)"
  (cd "$replay" && npm ci --no-audit --no-fund --loglevel=error)
fi
