#!/usr/bin/env bash
# The test suite under the sanitizers (clang): every report stops the program, so it fails its test.
#   bash scripts/sanitize.sh address [--quick]   ASan + UBSan, into build-asan/ (shared with scripts/fuzz.sh)
#   bash scripts/sanitize.sh thread              TSan over the parallel bake and slice, into build-tsan/
#   bash scripts/sanitize.sh address --configure  only configure build-asan/ (scripts/fuzz.sh does so)
# address: the whole suite (GoogleTest executables and the CLI's Python tests, the binary under
# test being the sanitized xylo); --quick: the executables named in QUICK_ASAN below (what CI runs).
# Both also bake the default config at 0.5 mm with the sanitized xylo and check that its content
# hash is the one the normal build (build/) gives: the sanitizers change nothing in the numbers.
set -euo pipefail
cd "$(dirname "$0")/.."
kind=${1:?"usage: sanitize.sh address|thread [--quick]"}
quick=${2:-}
# The executables CI runs under ASan + UBSan (scripts/test.sh): the model, the bake and its file
# integrity (with the reader child), images and slices, the profile and image readers of fit.
QUICK_ASAN="xylo_model_tests xylo_integrity_tests xylo_bake_tests xylo_image_tests xylo_slice_tests xylo_fit_tests"
# TSan: the tests that run the bake and the slices on several threads (TBB's default: all cores).
TSAN_TESTS=(xylo_bake_tests "Bake.ThreadCountDoesNotChangeAVoxel:Bake.*Thread*:LeafBake.*"
            xylo_slice_tests "Slice.*")
case "$kind" in
  address) dir=build-asan; flags=(-DXYLO_SANITIZE=address,undefined -DXYLO_FUZZ=ON) ;;
  thread)  dir=build-tsan; flags=(-DXYLO_SANITIZE=thread) ;;
  *) echo "sanitize.sh: 'address' or 'thread', not '$kind'" >&2; exit 2 ;;
esac
CXX=clang++ cmake -S . -B "$dir" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo "${flags[@]}" \
  -DXYLO_BUILD_TESTS=ON -DXYLO_BUILD_BENCH=OFF -DXYLO_LTO=OFF >/dev/null
[ "$quick" = --configure ] && exit 0
export ASAN_OPTIONS=detect_leaks=1:abort_on_error=0:halt_on_error=1:allocator_may_return_null=1
export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
export TSAN_OPTIONS="halt_on_error=1:second_deadlock_stack=1:suppressions=$PWD/scripts/tsan.supp"
export LSAN_OPTIONS="suppressions=$PWD/scripts/lsan.supp"
if [ "$kind" = address ]; then
  if [ "$quick" = --quick ]; then
    # shellcheck disable=SC2086
    cmake --build "$dir" -j"$(nproc)" --target xylo $QUICK_ASAN
    for t in $QUICK_ASAN; do "$dir/tests/$t" --gtest_brief=1 >"$dir/$t.log" 2>&1 \
      || { tail -40 "$dir/$t.log" >&2; echo "sanitize.sh: $t failed under ASan+UBSan ($dir/$t.log)" >&2; exit 1; }; done
  else
    cmake --build "$dir" -j"$(nproc)"
    ctest --test-dir "$dir" --output-on-failure -j"$(nproc)" --timeout 3000
  fi
else
  cmake --build "$dir" -j"$(nproc)" --target xylo xylo_bake_tests xylo_slice_tests
  for ((i = 0; i < ${#TSAN_TESTS[@]}; i += 2)); do
    t=${TSAN_TESTS[i]}
    "$dir/tests/$t" --gtest_filter="${TSAN_TESTS[i+1]}" --gtest_brief=1 >"$dir/$t.log" 2>&1 \
      || { tail -60 "$dir/$t.log" >&2; echo "sanitize.sh: $t failed under TSan ($dir/$t.log)" >&2; exit 1; }
  done
fi
# The same voxels: the sanitized binary's content hash is the normal build's.
if [ -x build/tools/xylo ]; then
  tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
  build/tools/xylo bake configs/default.toml --set bake.voxel_mm=0.5 -o "$tmp/normal.vdb" -q
  "$dir/tools/xylo" bake configs/default.toml --set bake.voxel_mm=0.5 -o "$tmp/sanitized.vdb" -q
  a=$(build/tools/xylo verify --json "$tmp/normal.vdb" | /usr/bin/python3 -c 'import json,sys; print(json.load(sys.stdin)[0]["content_hash"])')
  b=$(build/tools/xylo verify --json "$tmp/sanitized.vdb" | /usr/bin/python3 -c 'import json,sys; print(json.load(sys.stdin)[0]["content_hash"])')
  [ "$a" = "$b" ] || { echo "sanitize.sh: the $kind build's content hash $b is not the normal build's $a" >&2; exit 1; }
  echo "sanitize.sh: content hash $a in both builds"
fi
echo "sanitize.sh: $kind${quick:+ $quick}: no report"
