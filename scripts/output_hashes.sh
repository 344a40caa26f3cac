#!/usr/bin/env bash
# Prints the SHA-256 of every output of a fixed matrix of runs over the samples and the generated
# benchmark rigs, and of their JSON reports with the run-specific fields removed: the golden list a
# refactoring step is checked against (the same list before and after means byte-identical behaviour).
# Usage: output_hashes.sh BUILD_DIR WORKDIR
set -euo pipefail
build=$1 work=$2
tool=$build/bin/gltf-retime
here=$(cd "$(dirname "$0")/.." && pwd)
rm -rf "$work" && mkdir -p "$work/in" "$work/out"
cp "$here"/samples/*.gltf "$here"/samples/*.glb "$here"/samples/*.bin "$here"/samples/*.png "$work/in/"
if [[ -x $build/bin/make_rigs ]]; then "$build/bin/make_rigs" "$work/in" >/dev/null; fi
if [[ -x $build/bin/make_big_animation ]]; then "$build/bin/make_big_animation" "$work/in/big.glb" 20 10 60 >/dev/null; fi
i=0
run() {  # OPTIONS...: every input, with these options, to a .glb and to a .gltf
  for f in "$work"/in/*.gltf "$work"/in/*.glb; do
    for ext in glb gltf; do
      local o="$work/out/$i"
      mkdir -p "$o"
      if "$tool" resample "$f" -o "$o/out.$ext" -q --report "$o/r.json" "$@" 2>"$o/err"; then
        for file in "$o"/out.*; do echo "$(sha256sum <"$file" | cut -c1-64) $(basename "$f") $ext $* $(basename "$file")"; done
        # the report, less what names this run's paths
        echo "$(sed -E 's#"(input|output)": "[^"]*"#"\1": ""#' "$o/r.json" | sha256sum | cut -c1-64) $(basename "$f") $ext $* report"
      else
        echo "exit $? $(basename "$f") $ext $* $(head -c 200 "$o/err")"
      fi
      rm -rf "$o"
      i=$((i + 1))
    done
  done
}
run --fps 24
run --fps 30
run --fps 30000/1001
run --fps 60 --reduce
run --fps 30 --reduce --quantize-rotations 16 --drop-rest-channels
run --fps 30 --reduce --vertex-tolerance 0.1%
run --speed 1.7 --trim 0.2:
run --speed 0.7 --trim 0.1:1.1 --fps 24
run --fps 24 --no-measure
