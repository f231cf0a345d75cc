#!/usr/bin/env bash
# Installs what foldspace needs on Debian 12 (as root, or with sudo) and configures + builds it.
# Usage: bash .ci/setup.sh [BUILD_DIR] [extra cmake args...]
set -euo pipefail
cd "$(dirname "$0")/.."
PKGS="build-essential cmake ninja-build pkgconf python3 libvulkan-dev mesa-vulkan-drivers vulkan-validationlayers
      vulkan-tools glslang-tools glslang-dev libglfw3-dev xvfb xauth libtinygltf-dev libglm-dev libstb-dev
      libopenexr-dev libjansson-dev libqhull-dev clang libclang-rt-14-dev clang-format-14"
missing=""
for p in $PKGS; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing="$missing $p"
done
if [ -n "$missing" ]; then
  echo "== installing:$missing"
  SUDO=""; [ "$(id -u)" -ne 0 ] && SUDO="sudo"
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends $missing
fi
# the full-resolution Stanford dragon of content/levels/pillared_fig18.json (too big for git)
bash content/tools/fetch_dragon.sh
BUILD=${1:-build}; shift || true
cmake -S . -B "$BUILD" -G Ninja "$@" > "$BUILD.configure.log" 2>&1 || { cat "$BUILD.configure.log"; exit 1; }
cmake --build "$BUILD" -j "$(nproc)"
