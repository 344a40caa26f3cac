#!/usr/bin/env bash
# Builds the real-exporter corpus into OUTDIR: small animated scenes made by Blender's bundled glTF
# exporter and three.js's GLTFExporter, then passed through gltfpack and the glTF-Transform CLI. Each
# file's SHA-256 is checked against expected.sha256, so an upgraded tool (a new Debian blender, a new
# lock file) is noticed: its files are tested like the others, and the hashes must be updated on purpose.
# Without Blender its files are left out (the tests that need them say so and skip); everything else
# is still built, the optimizers working on three.js's output.
# Usage: build.sh OUTDIR
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
out=$1
rm -rf "$out"
mkdir -p "$out"
bash "$here/install.sh"
bin=$here/node_modules/.bin

node "$here/three_scenes.mjs" "$out"

blender_version=
if command -v blender >/dev/null; then
  blender_version=$(dpkg-query -W -f='${Version}' blender 2>/dev/null || blender --version | head -1)
  if ! blender -b --factory-startup --python-exit-code 1 --python "$here/blender_scenes.py" -- "$out" >"$out/blender.log" 2>&1; then
    tail -20 "$out/blender.log" >&2
    echo "build.sh: the Blender export failed (log above)" >&2
    exit 1
  fi
else
  echo "build.sh: blender is not installed: the Blender corpus is left out" >&2
fi

optimize() {  # optimize INPUT STEM: every optimizer variant of one input
  local in=$out/$1 stem=$2
  [[ -f $in ]] || return 0
  "$bin/gltfpack" -i "$in" -o "$out/gltfpack_$stem.glb" >/dev/null
  "$bin/gltfpack" -i "$in" -o "$out/gltfpack_c_$stem.glb" -c >/dev/null
  "$bin/gltfpack" -i "$in" -o "$out/gltfpack_cc_$stem.glb" -cc >/dev/null
  "$bin/gltfpack" -i "$in" -o "$out/gltfpack_kn_$stem.glb" -kn >/dev/null
  for cmd in meshopt quantize draco resample dedup; do
    "$bin/gltf-transform" "$cmd" "$in" "$out/transform_${cmd}_$stem.glb" >/dev/null
  done
}
optimize blender_character.glb character
optimize three_arm.glb arm

# Versions, then the hashes.
{
  echo "blender ${blender_version:-not installed}"
  for p in three @gltf-transform/cli gltfpack; do
    echo "$p $(node -e "console.log(require('$here/node_modules/$p/package.json').version)")"
  done
} >"$out/versions.txt"
cd "$out"
status=0
while read -r hash name; do
  [[ -z $hash || $hash == \#* ]] && continue
  if [[ ! -f $name ]]; then
    if [[ $name == blender_* || $name == *_character.glb ]] && [[ -z $blender_version ]]; then continue; fi
    echo "build.sh: $name was not made" >&2
    status=1
    continue
  fi
  have=$(sha256sum "$name" | cut -d' ' -f1)
  if [[ $have != "$hash" ]]; then
    echo "build.sh: $name changed (sha256 $have, expected $hash): a tool's output changed ($(tr '\n' ',' <versions.txt)); check the new files pass the corpus tests, then update tests/corpus/expected.sha256" >&2
    status=1
  fi
done <"$here/expected.sha256"
for f in *.glb *.gltf *.bin; do
  grep -q " $f\$" "$here/expected.sha256" || { echo "build.sh: $f has no expected hash in tests/corpus/expected.sha256" >&2; status=1; }
done
echo "corpus: $(ls *.glb *.gltf | wc -l) files ($(tr '\n' ';' <versions.txt))"
exit $status
