#!/usr/bin/env bash
# Compact output on generated rigs shaped like the public files of the reduction targets, and on the
# 100-joint file: animation bytes of the source, of `resample --fps 30` and of `resample --fps 30 --reduce
# --quantize-rotations 16` (default tolerances), bytes per output key, the ratio to the unreduced output,
# the largest rotation deviation against the unreduced output, and what reducing costs in time.
# gltfpack's figures are the ones measured on the public files (the issue's table), for reference. Then
# the compressed class against gltfpack and glTF-Transform on what three.js plays (below).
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
  # The default vertex bound holds quantized rotations too: a deep chain whose 16-bit rounding alone
  # passes it is refused (exit 3), which the row then says.
  if ! "$tool" resample "$work/$f" -o "$work/small.glb" --fps 30 --reduce --quantize-rotations 16 --no-measure -q 2>"$work/err"; then
    printf '%-16s %9.1fK %11.1fK   refused: %s\n' "$f" "$(echo "$src / 1024" | bc -l)" "$(echo "$plain / 1024" | bc -l)" "$(sed 's/^[^:]*: error: [^:]*: //' "$work/err" | cut -c1-110)"
    continue
  fi
  t2=$(now)
  report=$("$tool" resample "$work/$f" -o "$work/small.glb" --fps 30 --reduce --quantize-rotations 16 --report - -q)
  small=$(echo "$report" | field 'r.files[0].animationBytes.out')
  keys=$(echo "$report" | field 'r.files[0].totals.keysOut')
  dev=$(echo "$report" | field 'Math.max(0,...r.files[0].animations.flatMap(a=>a.channels).filter(c=>c.reductionDeviation&&c.path=="rotation").map(c=>c.reductionDeviation.value)).toFixed(5)')
  awk -v f="$f" -v s="$src" -v p="$plain" -v q="$small" -v k="$keys" -v d="$dev" -v g="$ref" -v tp="$(( (t1 - t0) / 1000000 ))" -v tr="$(( (t2 - t1) / 1000000 ))" 'BEGIN {
    printf "%-16s %9.1fK %11.1fK %11.1fK %9d %10.2f %8.3f %12s %11s %4d/%-4d\n", f, s/1024, p/1024, q/1024, k, q/k, q/p, d, g, tr, tp }'
done
rm -f "$work/conv.glb" "$work/plain.glb" "$work/small.glb" "$work/err"
echo "(reduce ms: the reduced run / the plain run, both with --no-measure)"

# The compressed class against the optimizers, on what three.js plays: per input (the walk and the
# quadruped with their skinned meshes, an 8-joint leg, the 100-joint file), the animation bytes (bufferViews
# the animations' accessors use; a compressed view's stream), the same with the JSON of the animations and
# of those accessors (what a reader downloads for them), and the largest vertex displacement three.js plays
# against the source (tests/threejs/play.mjs; other tools' outputs with the source's meshes skinned by their
# joints, --bones-by-name, since they rebuild meshes), the decoded rotation keys' hemisphere flips, and for
# our runs the time of a run with --no-measure. "at gltfpack's error": our smallest output (by animation
# bytes with JSON) over a ladder of --vertex-tolerance values (a factor 1.5 apart, from 1/64 of gltfpack -cc's
# three.js figure up to 8 times it) whose three.js figure is at most gltfpack -cc's: the same played error budget,
# resampling included (a vertex tolerance bounds compaction alone, against the unreduced output).
here=$(cd "$(dirname "$0")/.." && pwd)
modules=${THREE_MODULES:-$(cd "$(dirname "$tool")/.." && pwd)/viewer/node_modules}
tools=${CORPUS_TOOLS:-$here/tests/corpus/node_modules/.bin}
if [[ ! -d $modules/three || ! -x $tools/gltfpack || ! -x $tools/gltf-transform ]]; then
  echo "(no three.js in $modules or no gltfpack/gltf-transform in $tools: the comparison with the optimizers is left out)"
  exit 0
fi
"$rigs" "$work" --skinned >/dev/null
[[ -f $work/leg8.glb ]] || "$big" "$work/leg8.glb" 8 10 60 16 >/dev/null
animationBytes() {  # GLB -> "bytes of the bufferViews its animations' accessors use (compressed: the stream), the same with
  # the animations' JSON and those accessors' (compact)"
  node -e "
const b=require('fs').readFileSync(process.argv[1]);const n=b.readUInt32LE(12);const j=JSON.parse(b.subarray(20,20+n).toString());
const views=new Set(),used=new Set();for(const a of j.animations||[])for(const s of a.samplers)for(const i of [s.input,s.output]){used.add(i);const v=j.accessors[i].bufferView;if(v!==undefined)views.add(v);}
let t=0;for(const v of views){const bv=j.bufferViews[v];const m=bv.extensions&&(bv.extensions.EXT_meshopt_compression||bv.extensions.KHR_meshopt_compression);t+=m?m.byteLength:bv.byteLength;}
let json=JSON.stringify(j.animations||[]).length;for(const i of used)json+=JSON.stringify(j.accessors[i]).length;
console.log(t+' '+(t+json))" "$1"
}
played() {  # SOURCE OUTPUT [--bones-by-name] -> "largest displacement, flips"
  node "$here/tests/threejs/play.mjs" --modules "$modules" "$@" | node -e "let s='';process.stdin.on('data',d=>s+=d).on('end',()=>{const r=JSON.parse(s);
let m=0,f=0;for(const a of r.animations){f+=a.flips.second;for(const k of a.skins)m=Math.max(m,k.maxDisplacement);}console.log(m.toExponential(3)+' '+f)})"
}
ms() { local t0 t1; t0=$(now); "$tool" "$@" --no-measure -q; t1=$(now); echo $(((t1 - t0) / 1000000)); }
row() {  # NAME FILE SOURCE [MS] [--bones-by-name]
  local name=$1 file=$2 src=$3 time=${4:-} by=${5:-}
  read -r err flips < <(played "$src" "$file" $by)
  read -r bytes withJson < <(animationBytes "$file")
  printf '  %-44s %11s %11s %11s %6s %9s\n' "$name" "$bytes" "$withJson" "$err" "$flips" "$time"
  last_err=$err
}
# The smallest output (animation bytes with JSON) over the ladder whose three.js figure is at most BUDGET.
atError() {  # SOURCE OUT BUDGET
  local src=$1 out=$2 budget=$3 best="" bestBytes="" vt
  for vt in $(awk -v b="$budget" 'BEGIN { for (v = b / 64; v <= 8 * b; v *= 1.5) printf "%.4g ", v }'); do
    "$tool" resample "$src" -o "$out.try.glb" --fps 30 --reduce --drop-rest-channels --compress meshopt --vertex-tolerance "$vt" -q || continue
    read -r err _ < <(played "$src" "$out.try.glb")
    read -r _ withJson < <(animationBytes "$out.try.glb")
    if awk -v e="$err" -v b="$budget" 'BEGIN { exit !(e <= b) }' && { [[ -z $bestBytes ]] || ((withJson < bestBytes)); }; then
      best=$vt bestBytes=$withJson
      mv "$out.try.glb" "$out"
    fi
  done
  rm -f "$out.try.glb"
  echo "$best"
}
echo
printf '  %-44s %11s %11s %11s %6s %9s\n' "" "anim bytes" "+JSON" "three.js" "flips" "ms"
for f in ${COMPRESSED_CLASS_FILES-skinned_walk.glb skinned_quadruped.glb leg8.glb big_x1.glb}; do
  in=$work/$f o=$work/cmp
  mkdir -p "$o"
  echo "$f (source: $(animationBytes "$in") bytes)"
  "$tools/gltfpack" -i "$in" -o "$o/gp_kn.glb" -af 30 -kn >/dev/null
  "$tools/gltfpack" -i "$in" -o "$o/gp_cc.glb" -af 30 -kn -cc >/dev/null
  "$tools/gltf-transform" resample "$in" "$o/gt_resample.glb" >/dev/null
  "$tools/gltf-transform" meshopt "$in" "$o/gt_meshopt.glb" >/dev/null
  plain=$(ms resample "$in" -o "$o/plain.glb" --fps 30)
  row "ours --fps 30" "$o/plain.glb" "$in" "$plain"
  row "ours --reduce" "$o/r.glb" "$in" "$(ms resample "$in" -o "$o/r.glb" --fps 30 --reduce)"
  row "ours --reduce -q16" "$o/rq.glb" "$in" "$(ms resample "$in" -o "$o/rq.glb" --fps 30 --reduce --quantize-rotations 16)"
  row "ours --compress meshopt" "$o/c.glb" "$in" "$(ms resample "$in" -o "$o/c.glb" --fps 30 --compress meshopt)"
  row "ours --reduce --compress meshopt" "$o/rc.glb" "$in" "$(ms resample "$in" -o "$o/rc.glb" --fps 30 --reduce --compress meshopt)"
  row "gltfpack -af 30 -kn" "$o/gp_kn.glb" "$in" "" --bones-by-name
  row "gltfpack -af 30 -kn -cc" "$o/gp_cc.glb" "$in" "" --bones-by-name
  gp=$last_err
  vt=$(atError "$in" "$o/m.glb" "$gp")
  if [[ -n $vt ]]; then
    row "ours at its error: --vertex-tolerance $vt" "$o/m.glb" "$in" \
      "$(ms resample "$in" -o "$o/m.glb" --fps 30 --reduce --drop-rest-channels --compress meshopt --vertex-tolerance "$vt")"
  else
    echo "  at gltfpack's error: no tolerance of the ladder plays within $gp"
  fi
  row "gltf-transform resample" "$o/gt_resample.glb" "$in" "" --bones-by-name
  row "gltf-transform meshopt" "$o/gt_meshopt.glb" "$in" "" --bones-by-name
  rm -rf "$o"
done
echo "(three.js: the largest vertex displacement, scene units; ms: one run with --no-measure, against the plain run's)"

# Source keys kept (issue 36's targets): gltfpack -af 0 -kn -cc against `convert --reduce --compress meshopt
# --vertex-tolerance E`, E = gltfpack's three.js figure. Convert keeps the source's times, so its unreduced output
# plays as the source does and E bounds what three.js shows against the source (the report's
# compactionVertexDeviation fraction is that over E). Files: the walk, the quadruped, the walk under a root scaled
# x200 (make_rigs), the 8-joint leg.
echo
echo "source keys kept: gltfpack -af 0 -kn -cc against ours at its played error"
printf '  %-44s %11s %11s %11s %6s %9s\n' "" "anim bytes" "+JSON" "three.js" "flips" "fraction"
for f in ${KEPT_CLASS_FILES-skinned_walk.glb skinned_quadruped.glb skinned_walk_x200.glb leg8.glb}; do
  in=$work/$f o=$work/kept
  mkdir -p "$o"
  echo "$f (source: $(animationBytes "$in") bytes)"
  "$tools/gltfpack" -i "$in" -o "$o/gp.glb" -af 0 -kn -cc >/dev/null
  row "gltfpack -af 0 -kn -cc" "$o/gp.glb" "$in" "" --bones-by-name
  gp=$last_err
  if "$tool" convert "$in" -o "$o/ours.glb" --reduce --compress meshopt --vertex-tolerance "$gp" --report "$o/r.json" -q; then
    fraction=$(field 'Math.max(...r.files[0].animations.flatMap(a=>a.compactionVertexDeviation||[]).map(c=>c.fraction)).toFixed(4)' <"$o/r.json")
    row "ours --vertex-tolerance $gp" "$o/ours.glb" "$in" "$fraction"
  else
    echo "  ours --vertex-tolerance $gp: refused"
  fi
  rm -rf "$o"
done
echo "(fraction: the report's largest compactionVertexDeviation value / limit over the skins and clips)"
