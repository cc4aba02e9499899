#!/usr/bin/env bash
# The deeper checks, after scripts/test.sh (which builds build/): the quick sanitizer run — the
# model, bake, image, slice, fit and mesh-intake test executables under ASan + UBSan (clang,
# build-asan/, shared with the fuzzers), a bake's content hash checked against build/'s — then each
# fuzz target for a fixed number of inputs from its seeds (repeatable: scripts/fuzz.sh --ci).
# About 14 minutes on 2 cores from cold, most of it building build-asan/ (ccache keeps later runs
# short). .ci/run runs it after test.sh. Longer ones, their own scripts: the whole suite under
# ASan + UBSan or TSan (scripts/sanitize.sh address|thread), random fuzzing (scripts/fuzz.sh SECONDS).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/deps.sh
bash scripts/build.sh  # the normal build whose content hash the sanitized bake must match
bash scripts/sanitize.sh address --quick
bash scripts/fuzz.sh --ci >/dev/null
echo "test_deep.sh: the sanitized tests and the fuzz targets passed"
