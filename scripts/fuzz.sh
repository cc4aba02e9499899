#!/usr/bin/env bash
# Builds the libFuzzer targets (tests/fuzz, clang with ASan and UBSan) into build-asan/ and runs
# each for SECONDS (default 300) from its seed corpus in tests/fuzz/corpus/TARGET, which it
# never changes: the run grows a copy in build-asan/corpus/TARGET. A crash, a leak, a sanitizer
# report or a broken property stops with its input in build-asan/artifacts/ and exit 1; make
# each one a regression test (and add its input to the seed corpus).
#   bash scripts/fuzz.sh [SECONDS] [TARGET...]     e.g. scripts/fuzz.sh 3600 fuzz_rings
# CI's short form, `scripts/fuzz.sh --ci [TARGET...]`, is repeatable: each target runs a fixed
# number of inputs (about 10 s' worth on the CI machine, at most a minute) from a fixed seed and
# a fresh copy of its seeds, so a commit's fuzz stage finds what it found on the developer's run
# of .ci/run, not a new random input each time (the random long runs are this script's other use).
set -euo pipefail
cd "$(dirname "$0")/.."
ci=0
if [ "${1:-}" = --ci ]; then ci=1; shift; seconds=60; else seconds=${1:-300}; shift || true; fi
targets=("$@")
# Inputs per target in --ci (measured: ~10 s each under ASan + UBSan on 2 cores).
declare -A ci_runs=([fuzz_config]=8000 [fuzz_rings]=25000 [fuzz_manifest]=30000 [fuzz_profile]=80000
                    [fuzz_image]=250 [fuzz_mesh]=300 [fuzz_vdb_digest]=1500 [fuzz_vdb_read]=90)
[ ${#targets[@]} -gt 0 ] || targets=(fuzz_config fuzz_rings fuzz_manifest fuzz_profile fuzz_image fuzz_mesh fuzz_vdb_digest fuzz_vdb_read)
bash scripts/sanitize.sh address --configure  # build-asan/: shared with the ASan + UBSan test build
cmake --build build-asan -j"$(nproc)" --target "${targets[@]}"
mkdir -p build-asan/artifacts
# The targets write each input to a file in $TMPDIR (the readers take paths): their own folder,
# emptied after the run (a run that ends mid-input leaves that input's file).
export TMPDIR=$PWD/build-asan/fuzz-tmp
rm -rf "$TMPDIR" && mkdir -p "$TMPDIR"
trap 'rm -rf "$TMPDIR"' EXIT
# --ci's runs are the same from run to run only if the process is: no periodic reload of the corpus
# (-reload=0), and where the machine allows, the same addresses (no ASLR) and process id (its own
# pid namespace; the targets' temporary files are named by it).
fixed=()
if [ $ci = 1 ]; then
  setarch -R true 2>/dev/null && fixed+=(setarch -R)
  unshare -p -f true 2>/dev/null && fixed+=(unshare -p -f)
fi
for t in "${targets[@]}"; do
  seeds=tests/fuzz/corpus/${t#fuzz_}
  work=build-asan/corpus/${t#fuzz_}
  [ -d "$seeds" ] || { echo "fuzz.sh: $t has no seed corpus at $seeds" >&2; exit 2; }
  budget=()
  if [ $ci = 1 ]; then
    work=build-asan/corpus-ci/${t#fuzz_}
    rm -rf "$work"
    budget=(-seed=1 -runs="${ci_runs[$t]}" -reload=0)
    echo "fuzz.sh: $t, ${ci_runs[$t]} inputs from seed 1 and $(ls "$seeds" | wc -l) seeds"
  else
    echo "fuzz.sh: $t for ${seconds} s from $(ls "$seeds" | wc -l) seeds"
  fi
  mkdir -p "$work"
  cp -n "$seeds"/* "$work"/ 2>/dev/null || true
  # A hang is a finding, except where xylo bounds it itself: the .vdb reader child has an alarm
  # of 30 s (vdb_io.cpp), which a libFuzzer timeout must not pre-empt.
  # The mesh repair of a self-intersecting part is legitimately slow under ASan (a 170-byte cube
  # with crossed faces: 1.1 s of intake in the release build, over 10 s under ASan, found in CI):
  # a minute, not the default ten seconds.
  timeout=10
  [ "$t" = fuzz_vdb_read ] && timeout=70
  [ "$t" = fuzz_mesh ] && timeout=60
  if ! "${fixed[@]}" build-asan/tests/fuzz/"$t" "${budget[@]}" -max_total_time="$seconds" -max_len=16384 -timeout="$timeout" -rss_limit_mb=2048 \
        -artifact_prefix=build-asan/artifacts/"$t"- -print_final_stats=1 "$work" "$seeds" \
        > build-asan/"$t".log 2>&1; then
    grep -E "ERROR|SUMMARY|Test unit written" build-asan/"$t".log | head -5 >&2
    echo "fuzz.sh: $t failed; its input is in build-asan/artifacts/ and the log in build-asan/$t.log" >&2
    exit 1
  fi
  grep -E "^stat::number_of_executed_units" build-asan/"$t".log | sed "s/^/  /" || true
done
echo "fuzz.sh: no failure in ${#targets[@]} targets"
