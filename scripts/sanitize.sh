#!/usr/bin/env bash
# The sanitizer pass CI runs after the test suite: a clang build with AddressSanitizer and
# UndefinedBehaviorSanitizer, the whole test suite against it, then short libFuzzer runs of the full
# pipeline (seeded with the samples and the hostile inputs) and of table import. Usage: scripts/sanitize.sh [FUZZ_SECONDS]
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=${1:-60}
build=build-sanitize
flags="-fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer -g -O1"
cmake -S . -B "$build" -G Ninja -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++ \
  -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_C_FLAGS="$flags" -DCMAKE_CXX_FLAGS="$flags" \
  -DCMAKE_EXE_LINKER_FLAGS="-fsanitize=address,undefined" -DCMAKE_MODULE_LINKER_FLAGS="" \
  -DRETIME_BUILD_TESTS=ON -DRETIME_BUILD_BENCH=OFF -DRETIME_BUILD_FUZZ=ON -DRETIME_CHECK_JSON_LOOKUPS=OFF \
  -DRETIME_BUILD_PYTHON=OFF >/dev/null  # an ASan extension cannot load into a Python built without it
cmake --build "$build"
export ASAN_OPTIONS=detect_leaks=1:abort_on_error=1:verify_asan_link_order=0
export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
# the installed-package test builds a consumer without the sanitizer flags: covered by the main run
# (the format, layer and docs checks read sources, not the build: the main run has them)
ctest --test-dir "$build" --output-on-failure -j2 -E 'install_and_consume|^format$|^layers$|^docs_links$' 
corpus=$(mktemp -d)
trap 'rm -rf "$corpus"' EXIT
"$build/bin/make_hostile" "$corpus/hostile" >/dev/null
mkdir -p "$corpus/seeds" "$corpus/tables"
cp samples/*.glb samples/*.gltf "$corpus/seeds/"
cp "$corpus/hostile/seeds/"* "$corpus/seeds/"
# Real optimizers' output, as the suite's corpus fixture built it: meshopt-compressed and quantized files,
# so the fuzzer starts inside the meshopt decoder and the quantized readers.
for f in gltfpack_arm gltfpack_c_arm gltfpack_cc_arm transform_meshopt_arm transform_quantize_arm; do
  cp "$build/tests/corpus/$f.glb" "$corpus/seeds/" 2>/dev/null || true
done
for as in quat euler:ZXY axis-angle matrix; do
  for ext in csv json; do
    "$build/bin/gltf-retime" tracks export samples/arm.gltf --as "$as" --path all -o "$corpus/tables/${as/:/_}.$ext" 2>/dev/null
  done
done
# A crashing input is kept outside the temporary folder, and the sanitizer's report is printed whole
# (the final statistics alone do not say what broke).
artifacts=${RETIME_FUZZ_ARTIFACTS:-/tmp/retime-fuzz-artifacts}
mkdir -p "$artifacts"
fuzz() {  # HARNESS SECONDS MAX_LEN SEEDS [LIBFUZZER OPTIONS]
  if ! "$build/bin/$1" -max_total_time="$2" -max_len="$3" -timeout=10 -rss_limit_mb=2048 -print_final_stats=1 \
    -artifact_prefix="$artifacts/" "${@:5}" "$4" >"$corpus/$1.log" 2>&1; then
    grep -m1 -A60 -E "ERROR: |runtime error: |ALARM|out-of-memory" "$corpus/$1.log" || tail -n 60 "$corpus/$1.log"
    grep -E "Test unit written to" "$corpus/$1.log" || true
    echo "sanitize: $1 found a failing input (kept in $artifacts)" >&2
    exit 1
  fi
  tail -n 8 "$corpus/$1.log"
}
fuzz fuzz_read "$seconds" 65536 "$corpus/seeds"
fuzz fuzz_table "$(( (seconds + 2) / 3 ))" 16384 "$corpus/tables"
# URIs: seeded with the attacks the boundary tests make, the dictionary adding their pieces.
mkdir -p "$corpus/uris"
i=0
for u in "../../outside/secret.png" "%2e%2e/%2e%2e/outside/secret.png" "file:///etc/passwd" "/proc/self/mem" "fifo.png" \
         "link_out.png" "dir_out/secret.png" "../out/out.gltf" "out.0123456789abcdef.bin" ".out.gltf.gltf-retime-1-0123456789abcdef.tmp" \
         "notes.txt" "link_in.png"; do
  for mode in 0 1 2 3 4 5; do printf "\\x$(printf %02x $mode)%s" "$u" >"$corpus/uris/$i-$mode"; done
  i=$((i + 1))
done
fuzz fuzz_uri "$(( (seconds + 2) / 3 ))" 512 "$corpus/uris" -dict=tests/fuzz/uri.dict
echo "sanitize: tests and $(( seconds + 2 * ((seconds + 2) / 3) ))s of fuzzing (files, tables, then URIs) passed"
