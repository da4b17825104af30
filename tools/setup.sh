#!/usr/bin/env bash
# Installs every system package nalu-rs needs on a bare Debian 12 machine (idempotent).
# Vulkan loader + lavapipe + validation layers for running, shaderc/glslang static libs for the
# shader build, Xvfb and X11/xkb libraries so the viewer gets a real window in tests, g++ for
# the FLIP image metric (nv-flip-sys builds NVIDIA's C++ with cc).
set -euo pipefail

PACKAGES=(
  mesa-vulkan-drivers libvulkan1 libvulkan-dev vulkan-validationlayers vulkan-tools
  libshaderc-dev glslang-dev glslang-tools spirv-tools
  xvfb xauth libx11-dev libxcursor1 libxrandr2 libxi6 libxkbcommon0 libxkbcommon-x11-0 libx11-xcb1
  pkg-config g++
)

missing=()
for p in "${PACKAGES[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "setup: all ${#PACKAGES[@]} system packages already installed"
  exit 0
fi

if ! command -v apt-get >/dev/null 2>&1; then
  echo "setup: error: missing packages (${missing[*]}) and no apt-get on this machine." >&2
  echo "setup: install them with your package manager (Debian 12 names listed above)." >&2
  exit 1
fi

SUDO=""
if [ "$(id -u)" -ne 0 ]; then
  if command -v sudo >/dev/null 2>&1; then SUDO="sudo"; else
    echo "setup: error: need root (or sudo) to install: ${missing[*]}" >&2; exit 1
  fi
fi

echo "setup: installing ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
echo "setup: installed ${missing[*]}"
