#!/usr/bin/env bash
# The README's first command: installs what is missing (as root), builds xylo, and runs the
# main job — baking the default config (configs/default.toml) to out/default.vdb.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/deps.sh
bash scripts/build.sh
mkdir -p out
./build/tools/xylo bake configs/default.toml -o out/default.vdb
./build/tools/xylo info --brief out/default.vdb
