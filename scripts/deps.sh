#!/usr/bin/env bash
# Installs the Debian 12 packages xylo builds, tests and benchmarks with; installs only what is missing.
set -euo pipefail

packages=(
  build-essential cmake ninja-build ccache pkg-config
  libopenvdb-dev libopenvdb-tools python3-openvdb libnanovdb-dev libboost-iostreams-dev
  libtbb-dev libblosc-dev libopenexr-dev libimath-dev libjemalloc-dev
  libcgal-dev libgmp-dev libmpfr-dev libtet1.5-dev tetgen libtinygltf-dev
  libceres-dev libeigen3-dev
  libcli11-dev libtomlplusplus-dev nlohmann-json3-dev
  libpng-dev libgif-dev libcairo2-dev fonts-dejavu-core
  libgtest-dev libbenchmark-dev
  python3-numpy python3-pil
  calculix-ccx python3-meshio
)

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "deps: all ${#packages[@]} packages present"
  exit 0
fi

if [ "$(id -u)" -ne 0 ]; then
  echo "deps: missing packages: ${missing[*]}" >&2
  echo "deps: run as root (or: sudo $0) to install them" >&2
  exit 1
fi

echo "deps: installing ${#missing[@]} packages: ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
apt-get update -q
apt-get install -y -q --no-install-recommends "${missing[@]}"
