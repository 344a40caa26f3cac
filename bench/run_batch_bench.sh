#!/usr/bin/env bash
# Batch bookkeeping in one folder: N copies of the skinned arm (a .gltf, its .bin and its image) resampled
# from one folder into another, then rerun three ways: the same options (every output unchanged), other
# options (every output's buffer file replaced, so each old one must be checked against every glTF of the
# folder before it goes), and in place. The cost per file should not grow with N (linear bookkeeping):
# the last column is the per-file time at N over the one at the smallest N.
# Usage: run_batch_bench.sh GLTF_RETIME SAMPLES_DIR WORKDIR [COUNTS="250 1000 4000"]
set -euo pipefail
tool=$1 samples=$2 work=$3 counts=${4:-250 1000 4000}
ms() { local t0=${EPOCHREALTIME/[.,]/}; "$@" >/dev/null 2>&1; local t1=${EPOCHREALTIME/[.,]/}; echo $(((t1 - t0) / 1000)); }
printf '%-6s %10s %10s %10s %10s %12s %8s\n' files "first ms" "same ms" "other ms" "inplace ms" "ms per file" growth
base=""
for n in $counts; do
  rm -rf "$work/batch-$n"
  in="$work/batch-$n/in" out="$work/batch-$n/out"
  mkdir -p "$in"
  cp "$samples/arm.bin" "$samples/arm_albedo.png" "$in/"
  for ((i = 0; i < n; ++i)); do cp "$samples/arm.gltf" "$in/arm$i.gltf"; done
  first=$(ms "$tool" resample "$in" -o "$out" --fps 24 --no-measure -q)
  same=$(ms "$tool" resample "$in" -o "$out" --fps 24 --no-measure -q)
  other=$(ms "$tool" resample "$in" -o "$out" --fps 30 --no-measure -q)
  inplace=$(ms "$tool" resample "$in" --in-place --fps 30 --no-measure -q)
  per=$(awk -v t="$other" -v n="$n" 'BEGIN {printf "%.3f", t / n}')
  [[ -n $base ]] || base=$per
  printf '%-6s %10s %10s %10s %10s %12s %8s\n' "$n" "$first" "$same" "$other" "$inplace" "$per" "$(awk -v a="$per" -v b="$base" 'BEGIN {printf "%.2fx", a / b}')"
  # every output is still whole: as many .gltf as inputs, each with its buffer, no temporaries
  [[ $(ls "$out" | grep -c '\.gltf$') == "$n" ]] || { echo "run_batch_bench: outputs missing" >&2; exit 1; }
  ! ls -a "$out" "$in" | grep -q 'gltf-retime-' || { echo "run_batch_bench: temporaries left" >&2; exit 1; }
  rm -rf "$work/batch-$n"
done
