#!/usr/bin/env bash
# ctest python_blender: Blender exports an animated scene with its glTF exporter and retimes it with the
# gltf_retime module in the same process (blender_retime.py). Exit 77 (skipped) when Blender is absent.
# Usage: blender.sh BUILD/python
set -euo pipefail
module_dir=$1
if ! command -v blender >/dev/null; then
  echo "python_blender: skipped: no blender on PATH (Debian: apt-get install blender)"
  exit 77
fi
scratch=$(mktemp -d)
trap 'rm -rf "$scratch"' EXIT
# Blender writes its configuration under HOME; a scratch one keeps the user's out of the test.
HOME=$scratch timeout 110 blender --background --factory-startup --python-exit-code 1 \
  --python "$(dirname "$0")/blender_retime.py" -- "$module_dir" "$scratch"
