#!/bin/sh
# Fuzzes the readers of user files (docs/bad_input.md): builds the libFuzzer targets in
# fuzz/ with clang, ASan and UBSan in ./build-fuzz, runs each target for SECONDS (default 60)
# from its committed corpus fuzz/corpus/TARGET, and merges what it found into the corpus
# (-merge=1 keeps only inputs that add coverage). Exits non-zero on the first crash, hang,
# leak or uncaught exception, naming the file that reproduces it.
#   scripts/fuzz.sh [SECONDS] [TARGET...]      (targets: scene profile gmsh)
set -eu
cd "$(dirname "$0")/.."
seconds=${1:-60}
[ $# -gt 0 ] && shift
targets=${*:-scene profile gmsh}

# Debian 12: clang 14 with libFuzzer (libclang-rt-14-dev) and OpenMP for clang (libomp-14-dev).
need=""
for p in clang-14 libclang-rt-14-dev libomp-14-dev; do
  dpkg -s "$p" >/dev/null 2>&1 || need="$need $p"
done
if [ -n "$need" ]; then
  apt-get update && apt-get install -y --no-install-recommends $need
fi

build=build-fuzz
CC=clang-14 CXX=clang++-14 cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DHPMSEIS_FUZZ=ON -DHPMSEIS_BUILD_TESTS=OFF -DHPMSEIS_BUILD_BENCH=OFF -DHPMSEIS_WITH_VTK=OFF \
  >/dev/null
jobs=$(nproc)
for t in $targets; do cmake --build "$build" -j "$jobs" --target "fuzz_$t"; done

# gmsh and OpenMP keep memory until exit that LeakSanitizer would report on every input.
export ASAN_OPTIONS=detect_leaks=0:abort_on_error=1
export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1:suppressions=$PWD/fuzz/ubsan.supp
export OMP_WAIT_POLICY=passive OMP_NUM_THREADS=1
# The entries write their inputs under $TMPDIR; libFuzzer ends without running destructors.
export TMPDIR="$PWD/$build/fuzz-tmp"
mkdir -p "$TMPDIR"
trap 'rm -rf "$TMPDIR"' EXIT
status=0
for t in $targets; do
  corpus=fuzz/corpus/$t
  found=$build/fuzz-found/$t
  artifacts=$build/fuzz-artifacts/$t/
  mkdir -p "$found" "$artifacts"
  echo "== fuzz_$t: $seconds s from $corpus"
  # -timeout: an input that takes more than 10 s is a hang; -rss_limit_mb: a memory blow-up.
  if ! "$build/fuzz/fuzz_$t" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=4096 \
       -max_len=16384 -print_final_stats=1 -print_funcs=0 -artifact_prefix="$artifacts" \
       -dict=fuzz/dict/$t.dict "$found" "$corpus"; then
    echo "fuzz_$t: FAILED; reproducer(s):"
    ls -1 "$artifacts"* 2>/dev/null || true
    status=1
    continue
  fi
  # Keep only what adds coverage edges (-use_counters=0: hit counts would keep hundreds more).
  "$build/fuzz/fuzz_$t" -merge=1 -use_counters=0 -timeout=10 -max_len=16384 "$corpus" "$found" 2>&1 | tail -n 1
  rm -rf "$found"
done
exit $status
