#!/usr/bin/env bash
# Regenerates the README's pictures rendered by Blender (Cycles, headless) from xylo's grids with
# tools/blender/xylo_render.py as solid wood:
#   docs/figures/bake-blender.png  a block of configs/default.toml baked at 0.25 mm;
#   docs/figures/chair-vdb-blender.png  the chair of configs/furniture cut into its 14 parts'
#     .vdb files at 0.5 mm (each in the chair's frame), rendered together: the chair assembled.
# Usage: scripts/render_bake.sh [FIGURES_DIR]   (about two minutes on 2 cores)
set -euo pipefail
cd "$(dirname "$0")/.."
figures="${1:-docs/figures}"
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
render() { blender -b --python tools/blender/xylo_render.py -- "$@" | grep -E "Saved|error" || true; }
# A block 60 x 80 x 60 mm beside the pith (x 5..65, z -25..35 mm), 60 to 140 mm up the log.
build/tools/xylo bake configs/default.toml --region 5,60,-25,65,140,35 --voxel 0.25 --grids density,color \
  -o "$tmp/block.vdb" -q
render "$tmp/block.vdb" "$figures/bake-blender.png" --samples 64 --size 800,600
# The chair's parts as grids only (density and colour), from the furniture example's log.
build/tools/xylo cut configs/furniture/oak-log.toml --cutlist configs/furniture/chair.toml -o "$tmp/chair" \
  --outputs vdb --grids density,color --voxel 0.5 -q
render "$tmp"/chair/*.vdb "$figures/chair-vdb-blender.png" --samples 64 --size 800,800
for f in bake-blender chair-vdb-blender; do
  test -s "$figures/$f.png"
  echo "wrote $figures/$f.png"
done
