#!/usr/bin/env bash
# The README's second command, what a developer runs after every change: installs what is missing
# (as root), builds, and runs the whole CTest suite — model, bake, slices, cutting, FE, fitting,
# the CLI (a CTest test per Python module), the docs' own checks, the Slurm end-to-end test and the
# quick form of every benchmark (label bench: proves each script runs; times are not asserted).
# About 4 minutes after the set-up's build on 2 cores (README, "Two commands").
# The deeper stages — the suite's core under ASan + UBSan and the fuzzers — are scripts/test_deep.sh,
# which .ci/run runs after this.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/deps.sh
bash scripts/build.sh
ctest --test-dir build --output-on-failure -j"$(nproc)" --timeout 900
echo "test.sh: all tests and quick benchmarks passed"
