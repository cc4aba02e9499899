#!/usr/bin/env bash
# The test suite under the sanitizers (clang): every report stops the program, so it fails its test.
#   bash scripts/sanitize.sh address [--quick]   ASan + UBSan, into build-asan/ (shared with scripts/fuzz.sh)
#   bash scripts/sanitize.sh thread              TSan over the parallel bake and slice, into build-tsan/
#   bash scripts/sanitize.sh address --configure  only configure build-asan/ (scripts/fuzz.sh does so)
# address: the whole suite (GoogleTest executables and the CLI's Python tests, the binary under
# test being the sanitized xylo); --quick: the executables named in QUICK_ASAN below (what CI runs).
# Both also bake the default config at 1.5 mm (tests/bake_hash.cpp) on 1 and 2 threads and check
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
# EXE or EXE=GTEST_FILTER; the species tests bake whole end faces at 0.01 mm, four minutes each
# under ASan, and stay for the whole run.
QUICK_ASAN="xylo_model_tests xylo_bake_tests=-Species.*:Shards.ManifestAndShardsAreChecked xylo_image_tests xylo_slice_tests xylo_fit_tests xylo_mesh_tests"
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
export TSAN_OPTIONS="halt_on_error=1:second_deadlock_stack=1"
export LSAN_OPTIONS="suppressions=$PWD/scripts/lsan.supp"
if [ "$kind" = address ]; then
  if [ "$quick" = --quick ]; then
    exes=()
    for q in $QUICK_ASAN; do exes+=("${q%%=*}"); done
    cmake --build "$dir" -j"$(nproc)" --target "${exes[@]}"
    # As many at once as there are cores; the first failure is shown with its log.
    pids=()
    for q in $QUICK_ASAN; do
      t=${q%%=*}; filter=${q#"$t"}; filter=${filter#=}
      "$dir/tests/$t" --gtest_brief=1 ${filter:+--gtest_filter="$filter"} >"$dir/$t.log" 2>&1 &
      pids+=("$!:$t")
      while [ "$(jobs -rp | wc -l)" -ge "$(nproc)" ]; do sleep 0.2; done
    done
    for p in "${pids[@]}"; do
      wait "${p%%:*}" || { t=${p#*:}; tail -40 "$dir/$t.log" >&2
        echo "sanitize.sh: $t failed under ASan+UBSan ($dir/$t.log)" >&2; exit 1; }
    done
  else
    cmake --build "$dir" -j"$(nproc)"
    ctest --test-dir "$dir" --output-on-failure -j"$(nproc)" --timeout 3000
  fi
else
  # TSan sees an order between threads only through code it instrumented, and Debian's libtbb is
  # not: every hand-over of a task from one thread to another (TBB's own queues, in libtbb.so)
  # reads as a race. So the tests run on Debian's own oneTBB, the source of the installed
  # version, built with TSan (TBB_SANITIZE=thread, its own CMake option) into build-tsan/tbb.
  tbb_lib=$dir/tbb/lib
  if [ ! -e "$tbb_lib/libtbb.so.12" ]; then
    version=$(dpkg-query -W -f='${Version}' libtbb12)
    src=$PWD/$dir/tbb/src
    rm -rf "$dir/tbb" && mkdir -p "$src/lists/partial" "$src/sources"
    cat > "$src/sources/deb-src.sources" <<SOURCES
Types: deb-src
URIs: http://deb.debian.org/debian
Suites: bookworm bookworm-updates
Components: main
Signed-By: /usr/share/keyrings/debian-archive-keyring.gpg
SOURCES
    : > "$src/sources.list"  # none but the deb-src lines above
    apt=(-o "Dir::Etc::SourceList=$src/sources.list" -o "Dir::Etc::SourceParts=$src/sources" -o "Dir::State::Lists=$src/lists")
    apt-get "${apt[@]}" update >/dev/null
    (cd "$src" && apt-get "${apt[@]}" source --download-only "onetbb=$version" >/dev/null 2>&1)
    dpkg-source --no-check -x "$src"/onetbb_*.dsc "$src/onetbb" >/dev/null
    CC=clang CXX=clang++ cmake -S "$src/onetbb" -B "$dir/tbb/build" -G Ninja -DCMAKE_BUILD_TYPE=Release \
      -DTBB_SANITIZE=thread -DTBB_TEST=OFF -DTBB_EXAMPLES=OFF -DTBB_STRICT=OFF -DTBBMALLOC_BUILD=OFF >/dev/null
    cmake --build "$dir/tbb/build" -j"$(nproc)" --target tbb >/dev/null
    mkdir -p "$tbb_lib" && cp -a "$dir"/tbb/build/*_release/libtbb.so* "$tbb_lib"/
    echo "sanitize.sh: Debian's oneTBB $version built with TSan into $tbb_lib"
  fi
  export LD_LIBRARY_PATH=$PWD/$tbb_lib${LD_LIBRARY_PATH:+:$LD_LIBRARY_PATH}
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
want=$(env -u LD_LIBRARY_PATH build/tests/bake_hash configs/default.toml 1.5 2)  # on the system libtbb
for threads in 1 2; do
  got=$("$dir/tests/bake_hash" configs/default.toml 1.5 "$threads")
  [ "$got" = "$want" ] || { printf 'sanitize.sh: the %s build on %s threads hashes the default bake as\n%s\nand the normal build as\n%s\n' \
    "$kind" "$threads" "$got" "$want" >&2; exit 1; }
done
echo "sanitize.sh: the default bake at 1.5 mm hashes as the normal build's on 1 and 2 threads ($(echo "$want" | awk '/^grids/ {print $2}'))"
echo "sanitize.sh: $kind${quick:+ $quick}: no report"
