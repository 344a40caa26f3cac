#!/usr/bin/env bash
# Whole-process benchmark of `gltf-retime resample --fps 30` on generated animation-heavy files, next to
# a plain copy and a plain read of the same file measured in the same run. Prints wall time (median of
# RUNS), peak RSS, output keys per second, and ratios; then what measuring costs, and batch throughput
# of 20 files with -j 1 and -j 2.
# Usage: run_file_bench.sh GLTF_RETIME MAKE_BIG_ANIMATION WORKDIR [RUNS=9]
set -euo pipefail
tool=$1 gen=$2 work=$3 runs=${4:-9}
mkdir -p "$work"

# median wall milliseconds of a command run $runs times, after one warm-up run. The clock is bash's own
# (EPOCHREALTIME, microseconds): a `date` process per reading would add its start-up, a few ms here, to
# every figure and flatter the ratios to the fast copy.
median_wall() {
  "$@" >/dev/null 2>&1
  local times=() t0 t1
  for ((i = 0; i < runs; ++i)); do
    t0=${EPOCHREALTIME/[.,]/}; "$@" >/dev/null 2>&1; t1=${EPOCHREALTIME/[.,]/}
    times+=("$((t1 - t0))")
  done
  printf '%s\n' "${times[@]}" | sort -n | awk '{a[NR]=$1} END {printf "%.1f", a[int((NR+1)/2)]/1000}'
}
peak_kb() { /usr/bin/time -f '%M' "$@" 2>&1 >/dev/null | tail -1; }

# Per scale: the read floor (cat to /dev/null) and a copy, the default run (which measures its error)
# and the run with --no-measure, each as a ratio to the copy; peak RSS of both against the file size.
printf '%-6s %8s %8s %8s %9s %8s %8s %11s %8s %10s %13s %9s %10s\n' scale "file MB" "cat ms" "copy ms" "run ms" "run/copy" "run/cat" "no-meas ms" "nm/copy" "peak/file" "nm peak/file" "keys out" "keys/s nm"
for scale in 1 4 16; do
  joints=$((100 * scale))
  f="$work/big_x$scale.glb"
  [[ -f $f ]] || "$gen" "$f" "$joints" 60 120 >/dev/null
  size=$(stat -c %s "$f")
  cat "$f" >/dev/null
  readfloor=$(median_wall cat "$f")  # median_wall sends output to /dev/null
  copy=$(median_wall cp "$f" "$work/copy.glb")
  run=$(median_wall "$tool" resample "$f" -o "$work/out_x$scale.glb" --fps 30 -q)
  nm=$(median_wall "$tool" resample "$f" -o "$work/out_x$scale.glb" --fps 30 -q --no-measure)
  peak=$(peak_kb "$tool" resample "$f" -o "$work/out_x$scale.glb" --fps 30 -q)
  nmpeak=$(peak_kb "$tool" resample "$f" -o "$work/out_x$scale.glb" --fps 30 -q --no-measure)
  keys=$("$tool" resample "$f" -o "$work/out_x$scale.glb" --fps 30 2>&1 | sed -n 's/.* -> \([0-9]*\) keys.*/\1/p')
  awk -v s="$scale" -v size="$size" -v cf="$readfloor" -v c="$copy" -v r="$run" -v n="$nm" -v p="$peak" -v np="$nmpeak" -v k="$keys" 'BEGIN {
    printf "x%-5s %8.1f %8.1f %8.1f %9.1f %8.2f %8.2f %11.1f %8.2f %10.2f %13.2f %9d %10.3g\n", s, size/1e6, cf, c, r, r/c, r/cf, n, n/c, p*1024/size, np*1024/size, k, k/(n/1000) }'
done
rm -f "$work/copy.glb"

# What measuring costs (it is on by default): the run against the run with --no-measure, on the base file
# and on a skinned character (50 joints, 3000 vertices, 10 s at 30 fps, resampled to 24 fps).
char="$work/character.glb"
[[ -f $char ]] || "$gen" "$char" 50 10 30 60 >/dev/null
for case in "$work/big_x1.glb 30" "$char 24"; do
  set -- $case
  with=$(median_wall "$tool" resample "$1" -o "$work/measured.glb" --fps "$2" -q)
  without=$(median_wall "$tool" resample "$1" -o "$work/measured.glb" --fps "$2" -q --no-measure)
  awk -v f="$(basename "$1")" -v a="$with" -v b="$without" 'BEGIN { printf "measuring %-16s %8.1f ms, --no-measure %8.1f ms, ratio %.2f\n", f, a, b, a/b }'
done
rm -f "$work/measured.glb"

# Batch: 20 copies of the base file, -j 1 against -j 2.
mkdir -p "$work/batch"
for i in $(seq -w 1 20); do [[ -f $work/batch/f$i.glb ]] || cp "$work/big_x1.glb" "$work/batch/f$i.glb"; done
runs=3
j1=$(median_wall "$tool" resample "$work/batch" -o "$work/batch_out" --fps 30 -q -j 1)
j2=$(median_wall "$tool" resample "$work/batch" -o "$work/batch_out" --fps 30 -q -j 2)
awk -v a="$j1" -v b="$j2" 'BEGIN { printf "batch of 20: -j 1 %.0f ms, -j 2 %.0f ms, throughput ratio %.2f\n", a, b, a/b }'
