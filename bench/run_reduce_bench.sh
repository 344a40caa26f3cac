#!/usr/bin/env bash
# Compact output on generated rigs shaped like the public files of the reduction targets, and on the
# 100-joint file: animation bytes of the source, of `resample --fps 30` and of `resample --fps 30 --reduce
# --quantize-rotations 16` (default tolerances), bytes per output key, the ratio to the unreduced output,
# the largest rotation deviation against the unreduced output, and what reducing costs in time.
# gltfpack's figures are the ones measured on the public files (the table), for reference.
# Usage: run_reduce_bench.sh GLTF_RETIME MAKE_RIGS MAKE_BIG_ANIMATION WORKDIR
set -euo pipefail
tool=$1 rigs=$2 big=$3 work=$4
mkdir -p "$work"
"$rigs" "$work"
[[ -f $work/big_x1.glb ]] || "$big" "$work/big_x1.glb" 100 60 120 >/dev/null
now() { date +%s%N; }
field() {  # JSON report on stdin -> value of a JS expression over it (r)
  node -e "let s='';process.stdin.on('data',d=>s+=d).on('end',()=>{const r=JSON.parse(s);console.log($1)})"
}
printf '%-16s %10s %12s %12s %9s %10s %8s %12s %11s %10s\n' file "source" "--fps 30" "+reduce,q16" "keys" "B/key" "ratio" "max dev deg" "gltfpack" "reduce ms"
for entry in "walk.glb:10.3 KB" "quadruped.glb:27.0 KB" "big_x1.glb:5.77 MB"; do
  f=${entry%%:*} ref=${entry#*:}
  src=$("$tool" convert "$work/$f" -o "$work/conv.glb" --no-measure --report - -q | field 'r.files[0].animationBytes.in')
  plain=$("$tool" resample "$work/$f" -o "$work/plain.glb" --fps 30 --no-measure --report - -q | field 'r.files[0].animationBytes.out')
  t0=$(now)
  "$tool" resample "$work/$f" -o "$work/plain.glb" --fps 30 --no-measure -q
  t1=$(now)
  "$tool" resample "$work/$f" -o "$work/small.glb" --fps 30 --reduce --quantize-rotations 16 --no-measure -q
  t2=$(now)
  report=$("$tool" resample "$work/$f" -o "$work/small.glb" --fps 30 --reduce --quantize-rotations 16 --report - -q)
  small=$(echo "$report" | field 'r.files[0].animationBytes.out')
  keys=$(echo "$report" | field 'r.files[0].totals.keysOut')
  dev=$(echo "$report" | field 'Math.max(0,...r.files[0].animations.flatMap(a=>a.channels).filter(c=>c.reductionDeviation&&c.path=="rotation").map(c=>c.reductionDeviation.value)).toFixed(5)')
  awk -v f="$f" -v s="$src" -v p="$plain" -v q="$small" -v k="$keys" -v d="$dev" -v g="$ref" -v tp="$(( (t1 - t0) / 1000000 ))" -v tr="$(( (t2 - t1) / 1000000 ))" 'BEGIN {
    printf "%-16s %9.1fK %11.1fK %11.1fK %9d %10.2f %8.3f %12s %11s %4d/%-4d\n", f, s/1024, p/1024, q/1024, k, q/k, q/p, d, g, tr, tp }'
done
rm -f "$work/conv.glb" "$work/plain.glb" "$work/small.glb"
echo "(reduce ms: the reduced run / the plain run, both with --no-measure)"
