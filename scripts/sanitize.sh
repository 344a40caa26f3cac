#!/usr/bin/env bash
# The sanitizer pass CI runs after the test suite: a clang build with AddressSanitizer and
# UndefinedBehaviorSanitizer, the whole test suite against it, then a short libFuzzer run of the full
# pipeline seeded with the samples and the hostile inputs. Usage: scripts/sanitize.sh [FUZZ_SECONDS]
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=${1:-60}
build=build-sanitize
flags="-fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer -g -O1"
cmake -S . -B "$build" -G Ninja -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++ \
  -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_C_FLAGS="$flags" -DCMAKE_CXX_FLAGS="$flags" \
  -DCMAKE_EXE_LINKER_FLAGS="-fsanitize=address,undefined" -DCMAKE_MODULE_LINKER_FLAGS="" \
  -DRETIME_BUILD_TESTS=ON -DRETIME_BUILD_BENCH=OFF -DRETIME_BUILD_FUZZ=ON >/dev/null
cmake --build "$build"
export ASAN_OPTIONS=detect_leaks=1:abort_on_error=1:verify_asan_link_order=0
export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
# the installed-package test builds a consumer without the sanitizer flags: covered by the main run
ctest --test-dir "$build" --output-on-failure -j2 -E install_and_consume
corpus=$(mktemp -d)
trap 'rm -rf "$corpus"' EXIT
"$build/bin/make_hostile" "$corpus/hostile" >/dev/null
mkdir -p "$corpus/seeds"
cp samples/*.glb samples/*.gltf "$corpus/seeds/"
cp "$corpus/hostile/seeds/"* "$corpus/seeds/"
# A crashing input is kept outside the temporary folder, and the sanitizer's report is printed whole
# (the final statistics alone do not say what broke).
artifacts=${RETIME_FUZZ_ARTIFACTS:-/tmp/retime-fuzz-artifacts}
mkdir -p "$artifacts"
if ! "$build/bin/fuzz_read" -max_total_time="$seconds" -max_len=65536 -timeout=10 -rss_limit_mb=2048 \
  -print_final_stats=1 -artifact_prefix="$artifacts/" "$corpus/seeds" >"$corpus/fuzz.log" 2>&1; then
  grep -m1 -A60 -E "ERROR: |runtime error: |ALARM|out-of-memory" "$corpus/fuzz.log" || tail -n 60 "$corpus/fuzz.log"
  grep -E "Test unit written to" "$corpus/fuzz.log" || true
  echo "sanitize: the fuzzer found a failing input (kept in $artifacts)" >&2
  exit 1
fi
tail -n 8 "$corpus/fuzz.log"
echo "sanitize: tests and ${seconds}s of fuzzing passed"
