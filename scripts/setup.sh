#!/usr/bin/env bash
# Installs the Debian packages grugsim needs to build, test and plot.
# Idempotent: packages that are already present are not reinstalled, and
# when everything is present this does nothing and needs no network.
#   scripts/setup.sh          the build, tests and plots (gcc)
#   scripts/setup.sh --fuzz   also clang and its runtime (libFuzzer), for fuzz/ only
set -euo pipefail

pkgs=(
  build-essential cmake ninja-build pkg-config
  libsystemc-dev libglm-dev libtinygltf-dev libopenexr-dev
  libgtest-dev libbenchmark-dev libtomlplusplus-dev nlohmann-json3-dev
  libcli11-dev libpng-dev zlib1g-dev libembree-dev python3-matplotlib
)
case "${1:-}" in
  "") ;;
  --fuzz) pkgs+=(clang libclang-rt-14-dev) ;; # the normal build stays on gcc
  *) echo "usage: scripts/setup.sh [--fuzz]" >&2; exit 2 ;;
esac

missing=()
for p in "${pkgs[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "setup: all ${#pkgs[@]} packages present"
  exit 0
fi

echo "setup: installing ${missing[*]}"
SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
