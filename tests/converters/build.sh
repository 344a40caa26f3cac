#!/usr/bin/env bash
# Builds the converter corpus into OUTDIR: what converters make of other formats' files, made at test time from
# Debian's assimp-testmodels (never committed: the files come from Debian packages). Each source below is exported
# by assimp-utils to .glb (`-fglb2`) and .gltf + .bin (`-fgltf2`), and some are also opened by Blender's own
# importers (FBX, BVH, Collada) and saved by its bundled glTF exporter (blender_import.py). Every file's SHA-256
# is checked against expected.sha256, so an upgraded assimp or Blender shows up here, naming the changed files.
# The list is fixed, so every run makes the same files. Without Blender its files are left out (say so).
# Usage: build.sh OUTDIR
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
out=$1

if ! command -v assimp >/dev/null || ! dpkg-query -W -f='${Status}' assimp-testmodels 2>/dev/null | grep -q 'install ok installed'; then
  echo "build.sh: assimp-utils and assimp-testmodels are needed (bash scripts/install-deps.sh --tests)" >&2
  exit 1
fi
# Where Debian put the models: the folder holding FBX/ in the package's file list.
# (the listing is read whole first: grep -m1 on the pipe would stop dpkg with SIGPIPE, a failure under pipefail)
listing=$(dpkg -L assimp-testmodels)
models=$(grep -m1 '/FBX$' <<<"$listing" | sed 's|/FBX$||')
[[ -d $models ]] || { echo "build.sh: no FBX/ folder in assimp-testmodels' files" >&2; exit 1; }

# The assimp sources, each with why it is here. Animated and skinned files first; then files whose node layout or
# resources are what converters get wrong (matrices, pivots, mirroring, missing or embedded images).
assimp_sources=(
  FBX/animation_with_skeleton.fbx            # skinned mesh, one 0.83 s clip (a Blender-made FBX)
  FBX/huesitos.fbx                           # skinned bone rig, one 1.56 s clip
  FBX/spider.fbx                             # 19 rigid meshes on nodes assimp writes as matrices
  FBX/cubes_with_mirroring_and_pivot.fbx     # FBX pivots as "-Pivot" helper nodes, a mirroring (negative) scale
  FBX/close_to_identity_transforms.fbx       # matrices a rounding away from identity
  FBX/box_orphant_embedded_texture.fbx       # an embedded texture no material uses
  Collada/anims_with_full_rotations_between_keys.DAE  # 64 boxes on "-Pivot" children of animated nodes, full turns between keys
  Collada/duck.dae                           # a texture named by a relative path the export folder lacks
  Collada/cameras.dae                        # cameras on matrix nodes
  Collada/lights.dae                         # point, spot and directional lights on matrix nodes
  Collada/teapot_instancenodes.DAE           # one mesh instanced by several nodes
  X/BCN_Epileptic.X                          # skinned character, 171 channels, a 3.3 s clip
  X/Testwuson.X                              # skinned character, three clips, one of them a single instant
  X/fromtruespace_bin32.x                    # binary DirectX with a matrix root (trueSpace)
  X/kwxport_test_cubewithvcolors.x           # vertex colours, a matrix root (kwxport)
  MD5/SimpleCube.md5mesh                     # skinned md5mesh in its bind pose (Debian ships no .md5anim)
  B3D/WusonBlitz.b3d                         # the only Blitz3D file: a textured mesh
)
# Left out: X/anim_test.x (assimp 5.2.5 crashes on it, SIGSEGV), Collada/box_nested_animation.dae and
# Collada/library_animation_clips.dae (assimp's glTF exporter refuses them).

# The Blender sources: KIND:PATH (blender_import.py).
blender_sources=(
  fbx:FBX/animation_with_skeleton.fbx        # Blender's FBX importer on the skinned clip
  fbx:FBX/huesitos.fbx                       # and on the bone rig
  bvh:BVH/01_01.bvh                          # a CMU motion-capture take at 120 fps (first 120 frames)
  bvh:BVH/Boxing_Toes.bvh                    # a boxing take at 100 fps (first 120 frames)
  dae:Collada/anims_with_full_rotations_between_keys.DAE  # Blender's Collada importer on the 64 animated boxes
)

rm -rf "$out"
mkdir -p "$out/logs"
for rel in "${assimp_sources[@]}"; do
  base=$(basename "$rel")
  stem=assimp_${base%.*}_$(tr '[:upper:]' '[:lower:]' <<<"${base##*.}")
  for fmt in glb2:glb gltf2:gltf; do
    if ! assimp export "$models/$rel" "$out/$stem.${fmt#*:}" "-f${fmt%:*}" >"$out/logs/$stem.${fmt#*:}.log" 2>&1; then
      tail -5 "$out/logs/$stem.${fmt#*:}.log" >&2
      echo "build.sh: assimp export $rel -f${fmt%:*} failed (log above)" >&2
      exit 1
    fi
  done
  python3 "$here/zero_gaps.py" "$out/$stem.glb" "$out/$stem.gltf"
done

blender_version=
if command -v blender >/dev/null; then
  blender_version=$(dpkg-query -W -f='${Version}' blender 2>/dev/null || blender --version | head -1)
  if ! blender -b --factory-startup --python-exit-code 1 --python "$here/blender_import.py" -- "$out" "$models" "${blender_sources[@]}" \
    >"$out/logs/blender.log" 2>&1; then
    tail -20 "$out/logs/blender.log" >&2
    echo "build.sh: the Blender import and export failed (log above)" >&2
    exit 1
  fi
else
  echo "build.sh: blender is not installed: the Blender files are left out" >&2
fi

{
  echo "assimp $(dpkg-query -W -f='${Version}' assimp-utils)"
  echo "assimp-testmodels $(dpkg-query -W -f='${Version}' assimp-testmodels)"
  echo "blender ${blender_version:-not installed}"
} >"$out/versions.txt"
cd "$out"
status=0
while read -r hash name; do
  [[ -z $hash || $hash == \#* ]] && continue
  if [[ ! -f $name ]]; then
    if [[ $name == blender_* && -z $blender_version ]]; then continue; fi
    echo "build.sh: $name was not made" >&2
    status=1
    continue
  fi
  have=$(sha256sum "$name" | cut -d' ' -f1)
  if [[ $have != "$hash" ]]; then
    echo "build.sh: $name changed (sha256 $have, expected $hash): a converter's output changed ($(tr '\n' ',' <versions.txt)); check the new files pass converter_corpus and threejs_playback, then update tests/converters/expected.sha256" >&2
    status=1
  fi
done <"$here/expected.sha256"
for f in *.glb *.gltf *.bin; do
  grep -q " $f\$" "$here/expected.sha256" || { echo "build.sh: $f has no expected hash in tests/converters/expected.sha256" >&2; status=1; }
done
echo "converter corpus: $(ls *.glb *.gltf | wc -l) files ($(tr '\n' ';' <versions.txt))"
exit $status
