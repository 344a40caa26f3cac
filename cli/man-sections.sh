#!/usr/bin/env bash
# Writes a help2man include file with one section per subcommand, from `gltf-retime SUB --help`.
# Usage: man-sections.sh GLTF_RETIME OUT
set -euo pipefail
tool=$1 out=$2
{
  for sub in resample convert inspect tracks plot preview; do
    "$tool" "$sub" --help >/dev/null 2>&1 || continue
    echo "[${sub^^}]"
    "$tool" "$sub" --help 2>&1 | sed 's/^/ /; s/\\/\\\\/g'
    echo
  done
  echo "[SEE ALSO]"
  echo "The README of the gltf-retime repository documents the error figures, exit codes and guarantees."
} >"$out"
