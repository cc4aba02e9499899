#!/usr/bin/env bash
# Builds the libFuzzer targets (tests/fuzz, clang with ASan and UBSan) into build-asan/ and runs
# each for SECONDS (default 300) from its seed corpus in tests/fuzz/corpus/TARGET, which it
# never changes: the run grows a copy in build-asan/corpus/TARGET. A crash, a leak, a sanitizer
# report or a broken property stops with its input in build-asan/artifacts/ and exit 1; make
# each one a regression test (and add its input to the seed corpus).
#   bash scripts/fuzz.sh [SECONDS] [TARGET...]     e.g. scripts/fuzz.sh 3600 fuzz_rings
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=${1:-300}
shift || true
targets=("$@")
[ ${#targets[@]} -gt 0 ] || targets=(fuzz_config fuzz_rings fuzz_manifest fuzz_profile fuzz_image fuzz_mesh fuzz_vdb_digest fuzz_vdb_read)
bash scripts/sanitize.sh address --configure  # build-asan/: shared with the ASan + UBSan test build
cmake --build build-asan -j"$(nproc)" --target "${targets[@]}"
mkdir -p build-asan/artifacts
# The targets write each input to a file in $TMPDIR (the readers take paths): their own folder,
# emptied after the run (a run that ends mid-input leaves that input's file).
export TMPDIR=$PWD/build-asan/fuzz-tmp
rm -rf "$TMPDIR" && mkdir -p "$TMPDIR"
trap 'rm -rf "$TMPDIR"' EXIT
for t in "${targets[@]}"; do
  seeds=tests/fuzz/corpus/${t#fuzz_}
  work=build-asan/corpus/${t#fuzz_}
  [ -d "$seeds" ] || { echo "fuzz.sh: $t has no seed corpus at $seeds" >&2; exit 2; }
  mkdir -p "$work"
  cp -n "$seeds"/* "$work"/ 2>/dev/null || true
  echo "fuzz.sh: $t for ${seconds} s from $(ls "$seeds" | wc -l) seeds"
  # A hang is a finding, except where xylo bounds it itself: the .vdb reader child has an alarm
  # of 30 s (vdb_io.cpp), which a libFuzzer timeout must not pre-empt.
  # The mesh repair of a self-intersecting part is legitimately slow under ASan (a 170-byte cube
  # with crossed faces: 1.1 s of intake in the release build, over 10 s under ASan, found in CI):
  # a minute, not the default ten seconds.
  timeout=10
  [ "$t" = fuzz_vdb_read ] && timeout=70
  [ "$t" = fuzz_mesh ] && timeout=60
  if ! build-asan/tests/fuzz/"$t" -max_total_time="$seconds" -max_len=16384 -timeout="$timeout" -rss_limit_mb=2048 \
        -artifact_prefix=build-asan/artifacts/"$t"- -print_final_stats=1 "$work" "$seeds" \
        > build-asan/"$t".log 2>&1; then
    grep -E "ERROR|SUMMARY|Test unit written" build-asan/"$t".log | head -5 >&2
    echo "fuzz.sh: $t failed; its input is in build-asan/artifacts/ and the log in build-asan/$t.log" >&2
    exit 1
  fi
  grep -E "^stat::number_of_executed_units" build-asan/"$t".log | sed "s/^/  /" || true
done
echo "fuzz.sh: no failure in ${#targets[@]} targets"
