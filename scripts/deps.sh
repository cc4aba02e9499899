#!/usr/bin/env bash
# Installs the Debian 12 packages xylo builds, tests and benchmarks with; installs only what is missing.
set -euo pipefail

packages=(
  build-essential cmake ninja-build ccache pkg-config
  libopenvdb-dev libopenvdb-tools python3-openvdb libnanovdb-dev libboost-iostreams-dev
  libtbb-dev libblosc-dev libopenexr-dev libimath-dev libjemalloc-dev libxxhash-dev
  libcgal-dev libgmp-dev libmpfr-dev libtet1.5-dev tetgen libtinygltf-dev libtinyobjloader-dev
  libceres-dev libeigen3-dev
  libcli11-dev libtomlplusplus-dev nlohmann-json3-dev
  libpng-dev libgif-dev libcairo2-dev fonts-dejavu-core
  libgtest-dev libbenchmark-dev
  clang libclang-rt-14-dev
  python3-numpy python3-pil
  calculix-ccx python3-meshio
  blender
  slurmd slurmctld slurm-client munge
)

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

# The Khronos glTF validator (npm's gltf-validator; node and npm come with the machine), for the
# .glb tests: into /usr/local/lib/xylo-node, once.
validator=/usr/local/lib/xylo-node/node_modules/gltf-validator
if [ ! -d "$validator" ]; then
  if [ "$(id -u)" -ne 0 ]; then
    echo "deps: the glTF validator is missing: run as root (or: sudo $0) to install it" >&2
    exit 1
  fi
  echo "deps: installing the Khronos glTF validator (npm gltf-validator 2.0.0-dev.3.10)"
  mkdir -p /usr/local/lib/xylo-node
  npm install --prefix /usr/local/lib/xylo-node gltf-validator@2.0.0-dev.3.10 --no-audit --no-fund >/dev/null
fi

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
