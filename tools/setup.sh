#!/usr/bin/env bash
# Install every Debian package cilium needs (idempotent, no recommends).
# Usage: tools/setup.sh            (as root, or with sudo available)
# Skips apt entirely when every package is already installed.
set -euo pipefail

packages=(
  build-essential cmake ninja-build pkg-config git
  libsundials-dev libserialport-dev libcjson-dev
  liblapacke-dev libopenblas-dev
  libplplot-dev plplot-driver-cairo fonts-dejavu-core
  liblapacke-dev libopenblas-dev
  clang libclang-rt-14-dev clang-format
  gcc-arm-none-eabi libnewlib-arm-none-eabi binutils-arm-none-eabi
  qemu-system-arm
  python3
  libomp-dev libopenmpi-dev openmpi-bin
  dfu-util libelf-dev
  libgif-dev libpng-dev
  lintian
)

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q 'install ok installed'; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "setup: all ${#packages[@]} packages present"
  exit 0
fi

echo "setup: installing ${missing[*]}"
SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
echo "setup: done"
