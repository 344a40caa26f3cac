#!/usr/bin/env bash
# Whole-process benchmark of `gltf-retime resample --fps 30` on generated animation-heavy files, next to
# a plain copy and a plain read of the same file measured in the same run. Prints wall time (median of
# RUNS), peak RSS, output keys per second, and ratios; then what measuring costs, and batch throughput
# of 20 files with -j 1 and -j 2.
# Then the issue-25 ratios on their own lines: each run against the copy and the measuring run against
# --no-measure per scale, how the 4x and 16x runs grow over the 1x run (linear is 4 and 16), and the
# default run against gltfpack -af 30 on the 1x file (the corpus's pinned gltfpack, installed on first
# use; GLTFPACK=path overrides it).
# Usage: run_file_bench.sh GLTF_RETIME MAKE_BIG_ANIMATION WORKDIR [RUNS=9]
set -euo pipefail
tool=$1 gen=$2 work=$3 runs=${4:-9}
here=$(cd "$(dirname "$0")/.." && pwd)
mkdir -p "$work"

# Median wall milliseconds of each command (a string, run by eval), all run in turn $runs times after one
# warm-up round: interleaved, so that a host whose speed drifts over a minute (a shared VM's does) slows
# them alike and their ratios hold. The clock is bash's own (EPOCHREALTIME, microseconds): a `date`
# process per reading would add its start-up, a few ms here, to every figure and flatter the ratios to
# the fast copy. Output goes to /dev/null. The median CPU milliseconds (user + system, from bash's `time`)
# of each go to $work/cpu_medians in the same order: on a host whose neighbours come and go, CPU time drifts
# less than wall time, so a change is judged by both.
TIMEFORMAT='%3U %3S'
medians() {
  local -a times=() cpus=()
  local i c t0 t1 user sys
  for c in "$@"; do eval "$c" >/dev/null 2>&1; done
  for ((i = 0; i < runs; ++i)); do
    for ((c = 1; c <= $#; ++c)); do
      t0=${EPOCHREALTIME/[.,]/}; { time eval "${!c}" >/dev/null 2>&1; } 2>"$work/.cpu"; t1=${EPOCHREALTIME/[.,]/}
      times[c]+="$((t1 - t0)) "
      read -r user sys <"$work/.cpu"
      cpus[c]+="$(awk -v u="$user" -v s="$sys" 'BEGIN { printf "%.0f", (u + s) * 1e6 }') "
    done
  done
  # (the CPU file first: the caller reads it once the wall figures' line has come)
  for ((c = 1; c <= $#; ++c)); do
    printf '%s\n' ${cpus[c]} | sort -n | awk '{a[NR]=$1} END {printf "%.1f ", a[int((NR+1)/2)]/1000}'
  done >"$work/cpu_medians"
  echo >>"$work/cpu_medians"
  rm -f "$work/.cpu"
  for ((c = 1; c <= $#; ++c)); do
    printf '%s\n' ${times[c]} | sort -n | awk '{a[NR]=$1} END {printf "%.1f ", a[int((NR+1)/2)]/1000}'
  done
  echo  # read, which takes the figures, fails on a last line without its newline
}
q() { printf '%q' "$1"; }
peak_kb() { /usr/bin/time -f '%M' "$@" 2>&1 >/dev/null | tail -1; }

# Per scale: the read floor (cat to /dev/null) and a copy, the default run (which measures its error)
# and the run with --no-measure, each as a ratio to the copy; peak RSS of both against the file size.
declare -A runms nmms copyms runcpu nmcpu
printf '%-6s %8s %8s %8s %9s %8s %8s %11s %8s %10s %13s %9s %10s\n' scale "file MB" "cat ms" "copy ms" "run ms" "run/copy" "run/cat" "no-meas ms" "nm/copy" "peak/file" "nm peak/file" "keys out" "keys/s nm"
for scale in 1 4 16; do
  joints=$((100 * scale))
  f="$work/big_x$scale.glb"
  [[ -f $f ]] || "$gen" "$f" "$joints" 60 120 >/dev/null
  size=$(stat -c %s "$f")
  cat "$f" >/dev/null
  out="$(q "$tool") resample $(q "$f") -o $(q "$work/out_x$scale.glb") --fps 30 -q"
  read -r readfloor copy run nm < <(medians "cat $(q "$f")" "cp $(q "$f") $(q "$work/copy.glb")" "$out" "$out --no-measure")
  runms[$scale]=$run nmms[$scale]=$nm copyms[$scale]=$copy
  read -r _ _ runcpu[$scale] nmcpu[$scale] <"$work/cpu_medians"
  peak=$(peak_kb "$tool" resample "$f" -o "$work/out_x$scale.glb" --fps 30 -q)
  nmpeak=$(peak_kb "$tool" resample "$f" -o "$work/out_x$scale.glb" --fps 30 -q --no-measure)
  keys=$("$tool" resample "$f" -o "$work/out_x$scale.glb" --fps 30 2>&1 | sed -n 's/.* -> \([0-9]*\) keys.*/\1/p')
  awk -v s="$scale" -v size="$size" -v cf="$readfloor" -v c="$copy" -v r="$run" -v n="$nm" -v p="$peak" -v np="$nmpeak" -v k="$keys" 'BEGIN {
    printf "x%-5s %8.1f %8.1f %8.1f %9.1f %8.2f %8.2f %11.1f %8.2f %10.2f %13.2f %9d %10.3g\n", s, size/1e6, cf, c, r, r/c, r/cf, n, n/c, p*1024/size, np*1024/size, k, k/(n/1000) }'
done
rm -f "$work/copy.glb"

# The issue's targets, one ratio a line (each from the interleaved medians above).
for scale in 1 4 16; do
  awk -v s="$scale" -v c="${copyms[$scale]}" -v r="${runms[$scale]}" -v n="${nmms[$scale]}" 'BEGIN {
    printf "x%-3s --no-measure / cp %6.2f (target <= 2)   run / cp %6.2f   run / --no-measure %6.2f (target <= 2)\n", s, n/c, r/c, r/n }'
done
awk -v r1="${runms[1]}" -v r4="${runms[4]}" -v r16="${runms[16]}" -v n1="${nmms[1]}" -v n4="${nmms[4]}" -v n16="${nmms[16]}" 'BEGIN {
  printf "growth over x1: run x4 %.2f, x16 %.2f (target <= 16.5); --no-measure x4 %.2f, x16 %.2f\n", r4/r1, r16/r1, n4/n1, n16/n1 }'
# The same in CPU time (user + system of both cores): what the work costs, whatever the neighbours do.
for scale in 1 4 16; do
  awk -v s="$scale" -v r="${runcpu[$scale]}" -v n="${nmcpu[$scale]}" 'BEGIN {
    printf "x%-3s cpu: run %8.1f ms, --no-measure %7.1f ms, run / --no-measure %6.2f\n", s, r, n, r/n }'
done
awk -v r1="${runcpu[1]}" -v r16="${runcpu[16]}" 'BEGIN { printf "cpu growth over x1: run x16 %.2f\n", r16/r1 }'

# gltfpack -af 30 (resampling animations at 30 fps) on the 1x file against the default run.
gltfpack=${GLTFPACK:-$here/tests/corpus/node_modules/.bin/gltfpack}
if [[ ! -x $gltfpack && -z ${GLTFPACK:-} ]]; then bash "$here/tests/corpus/install.sh" >/dev/null 2>&1 || true; fi
if [[ -x $gltfpack ]]; then
  f="$work/big_x1.glb"
  out="$(q "$tool") resample $(q "$f") -o $(q "$work/out_x1.glb") --fps 30 -q"
  read -r gp run < <(medians "$(q "$gltfpack") -i $(q "$f") -o $(q "$work/gltfpack_x1.glb") -af 30" "$out")
  awk -v g="$gp" -v r="$run" 'BEGIN { printf "gltfpack -af 30 %.1f ms, run %.1f ms: run is %.2fx faster (target >= 3)\n", g, r, g/r }'
  rm -f "$work/gltfpack_x1.glb"
else
  echo "gltfpack: not installed (tests/corpus/install.sh), no ratio"
fi

# What measuring costs (it is on by default): the run against the run with --no-measure, on the base file
# and on a skinned character (50 joints, 3000 vertices, 10 s at 30 fps, resampled to 24 fps).
char="$work/character.glb"
[[ -f $char ]] || "$gen" "$char" 50 10 30 60 >/dev/null
for case in "$work/big_x1.glb 30" "$char 24"; do
  set -- $case
  cmd="$(q "$tool") resample $(q "$1") -o $(q "$work/measured.glb") --fps $(q "$2") -q"
  read -r with without < <(medians "$cmd" "$cmd --no-measure")
  awk -v f="$(basename "$1")" -v a="$with" -v b="$without" 'BEGIN { printf "measuring %-16s %8.1f ms, --no-measure %8.1f ms, ratio %.2f\n", f, a, b, a/b }'
done
rm -f "$work/measured.glb"

# Batch: 20 copies of the base file, -j 1 against -j 2.
mkdir -p "$work/batch"
for i in $(seq -w 1 20); do [[ -f $work/batch/f$i.glb ]] || cp "$work/big_x1.glb" "$work/batch/f$i.glb"; done
runs=3
cmd="$(q "$tool") resample $(q "$work/batch") -o $(q "$work/batch_out") --fps 30 -q"
read -r j1 j2 < <(medians "$cmd -j 1" "$cmd -j 2")
awk -v a="$j1" -v b="$j2" 'BEGIN { printf "batch of 20: -j 1 %.0f ms, -j 2 %.0f ms, throughput ratio %.2f\n", a, b, a/b }'
