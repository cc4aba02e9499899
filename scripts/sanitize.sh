#!/usr/bin/env bash
# The test suite under the sanitizers (clang): every report stops the program, so it fails its test.
#   bash scripts/sanitize.sh address [--quick]   ASan + UBSan, into build-asan/ (shared with scripts/fuzz.sh)
#   bash scripts/sanitize.sh thread              TSan over the parallel bake and slice, into build-tsan/
#   bash scripts/sanitize.sh address --configure  only configure build-asan/ (scripts/fuzz.sh does so)
# address: the whole suite (GoogleTest executables and the CLI's Python tests, the binary under
# test being the sanitized xylo); --quick: the executables named in QUICK_ASAN below (what CI runs).
# Both also bake the default config at 0.5 mm (tests/bake_hash.cpp) on 1 and 2 threads and check
# that its content hashes are the normal build's (build/): the sanitizers change no voxel.
set -euo pipefail
cd "$(dirname "$0")/.."
kind=${1:?"usage: sanitize.sh address|thread [--quick]"}
quick=${2:-}
# The executables CI runs under ASan + UBSan (scripts/test.sh), chosen to keep its build short:
# the model and config, the bake with its determinism tests, images, slices, fit's readers and
# solver, and the mesh intake. Not in it: the programs that need the whole xylo binary (the
# integrity tests and the CLI's) and the rest of cutting (parts, textures, FE meshes); the fuzz
# targets run beside it.
QUICK_ASAN="xylo_model_tests xylo_bake_tests xylo_image_tests xylo_slice_tests xylo_fit_tests xylo_mesh_tests"
# TSan: the tests that run the bake and the slices on several threads (TBB's default: all cores).
TSAN_TESTS=(xylo_bake_tests "Bake.ThreadCountDoesNotChangeAVoxel:Bake.*Thread*:LeafBake.*"
            xylo_slice_tests "Slice.*")
case "$kind" in
  address) dir=build-asan; flags=(-DXYLO_SANITIZE=address,undefined -DXYLO_FUZZ=ON) ;;
  thread)  dir=build-tsan; flags=(-DXYLO_SANITIZE=thread) ;;
  *) echo "sanitize.sh: 'address' or 'thread', not '$kind'" >&2; exit 2 ;;
esac
# -O1, as the sanitizers' authors advise: reports stay exact and the build is faster than -O3's
# (the content hash below shows that the voxels do not depend on it).
CXX=clang++ cmake -S . -B "$dir" -G Ninja -DCMAKE_BUILD_TYPE=Release -DCMAKE_CXX_FLAGS_RELEASE=-O1 "${flags[@]}" \
  -DXYLO_BUILD_TESTS=ON -DXYLO_BUILD_BENCH=OFF -DXYLO_LTO=OFF >/dev/null
[ "$quick" = --configure ] && exit 0
export ASAN_OPTIONS=detect_leaks=1:abort_on_error=0:halt_on_error=1:allocator_may_return_null=1
export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
export TSAN_OPTIONS="halt_on_error=1:second_deadlock_stack=1:suppressions=$PWD/scripts/tsan.supp"
export LSAN_OPTIONS="suppressions=$PWD/scripts/lsan.supp"
if [ "$kind" = address ]; then
  if [ "$quick" = --quick ]; then
    # shellcheck disable=SC2086
    cmake --build "$dir" -j"$(nproc)" --target $QUICK_ASAN
    for t in $QUICK_ASAN; do "$dir/tests/$t" --gtest_brief=1 >"$dir/$t.log" 2>&1 \
      || { tail -40 "$dir/$t.log" >&2; echo "sanitize.sh: $t failed under ASan+UBSan ($dir/$t.log)" >&2; exit 1; }; done
  else
    cmake --build "$dir" -j"$(nproc)"
    ctest --test-dir "$dir" --output-on-failure -j"$(nproc)" --timeout 3000
  fi
else
  cmake --build "$dir" -j"$(nproc)" --target xylo_bake_tests xylo_slice_tests
  for ((i = 0; i < ${#TSAN_TESTS[@]}; i += 2)); do
    t=${TSAN_TESTS[i]}
    "$dir/tests/$t" --gtest_filter="${TSAN_TESTS[i+1]}" --gtest_brief=1 >"$dir/$t.log" 2>&1 \
      || { tail -60 "$dir/$t.log" >&2; echo "sanitize.sh: $t failed under TSan ($dir/$t.log)" >&2; exit 1; }
  done
fi
# The same voxels: a bake's content hashes in this build, on 1 and on 2 threads, are the normal
# build's (build/, made first if it is not there).
[ -x build/tests/bake_hash ] || cmake --build build --target bake_hash >/dev/null
cmake --build "$dir" --target bake_hash >/dev/null
want=$(build/tests/bake_hash configs/default.toml 0.5 2)
for threads in 1 2; do
  got=$("$dir/tests/bake_hash" configs/default.toml 0.5 "$threads")
  [ "$got" = "$want" ] || { printf 'sanitize.sh: the %s build on %s threads hashes the default bake as\n%s\nand the normal build as\n%s\n' \
    "$kind" "$threads" "$got" "$want" >&2; exit 1; }
done
echo "sanitize.sh: the default bake at 0.5 mm hashes as the normal build's on 1 and 2 threads ($(echo "$want" | awk '/^grids/ {print $2}'))"
echo "sanitize.sh: $kind${quick:+ $quick}: no report"
