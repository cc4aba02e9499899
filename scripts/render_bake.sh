#!/usr/bin/env bash
# Regenerates the README's opening picture: a block of configs/default.toml baked by xylo
# (0.25 mm voxels, density and colour) and rendered by Blender (Cycles, headless) with
# tools/blender/xylo_render.py as solid wood. Usage: scripts/render_bake.sh [OUT.png]
set -euo pipefail
cd "$(dirname "$0")/.."
out="${1:-docs/figures/bake-blender.png}"
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
# A block 60 x 80 x 60 mm beside the pith (x 5..65, z -25..35 mm), 60 to 140 mm up the log.
build/tools/xylo bake configs/default.toml --region 5,60,-25,65,140,35 --voxel 0.25 --grids density,color \
  -o "$tmp/block.vdb" -q
blender -b --python tools/blender/xylo_render.py -- "$tmp/block.vdb" "$out" --samples 64 --size 800,600 \
  | grep -E "Saved|error" || true
test -s "$out"
echo "wrote $out"
