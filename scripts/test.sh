#!/usr/bin/env bash
# The README's second command: installs what is missing (as root), builds, and runs the whole
# test suite (model, bake, CLI) with CTest, plus quick runs of the bake, fit, cut, texture, hash and
# Slurm benchmarks, the quick sanitizer run and a short run of each fuzz target.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/deps.sh
bash scripts/build.sh
ctest --test-dir build --output-on-failure -j"$(nproc)" --timeout 900
# The benchmark's short form: proves the script and its reference tool work (figures from a
# full run are in the README; the machine is shared, so nothing here asserts on times).
/usr/bin/python3 bench/bench_bake.py --build build --quick --repeats 1 >/dev/null
build/bench/fit_speed --quick >/dev/null
/usr/bin/python3 bench/bench_cut.py --build build --quick >/dev/null
build/bench/field_speed configs/default.toml 1 1 list >/dev/null  # the point list gives the lattice's values
build/bench/texture_speed "" 1 1 1 leg >/dev/null  # textures against slices, small
# The sanitizers and the fuzzers share one clang build (build-asan/: ASan + UBSan, -O1): the
# quick set of test executables (scripts/sanitize.sh's QUICK_ASAN) with a bake's content hash
# checked against this build's, then each fuzz target for 10 s from its seeds. The whole suite
# under ASan + UBSan, TSan over the parallel bake and slice, longer fuzzing: scripts/sanitize.sh
# address|thread, scripts/fuzz.sh SECONDS.
bash scripts/sanitize.sh address --quick
bash scripts/fuzz.sh --ci >/dev/null
/usr/bin/python3 bench/bench_hash.py --build build --quick >/dev/null
/usr/bin/python3 bench/bench_slurm.py --build build --quick >/dev/null  # a private Slurm cluster, 1 and 2 shards
echo "test.sh: all tests passed"
