#!/usr/bin/env bash
# Writes a help2man include file: one section per subcommand, from `gltf-retime SUB --help`; EXIT STATUS, from
# the list `gltf-retime --help` ends with (cli/main.cpp); and SEE ALSO, the documents installed beside the tool.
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
  echo "[EXIT STATUS]"
  # "  N  text" starts a code's paragraph, a deeper indent continues it, anything else is a paragraph of its own.
  "$tool" --help | sed -n '/^Exit status:$/,/^$/p' | sed '1d; /^$/d; s/\\/\\\\/g' | while IFS= read -r line; do
    if [[ $line =~ ^\ \ ([0-9]+)\ \ (.*)$ ]]; then
      printf '.TP\n.B %s\n%s\n' "${BASH_REMATCH[1]}" "${BASH_REMATCH[2]}"
    elif [[ $line =~ ^\ {4,}(.*)$ ]]; then
      printf '%s\n' "${BASH_REMATCH[1]}"
    else
      printf '.PP\n%s\n' "$line"
    fi
  done
  echo
  echo "[SEE ALSO]"
  echo "The documents installed with gltf-retime, in share/doc/gltf-retime/ under its install prefix"
  echo "(/usr/local/share/doc/gltf-retime/ by default):"
  echo ".B commands.md"
  echo "(every command and option, and every case of each exit code),"
  echo ".B error-figures.md"
  echo "(what the figures of the summary and the report mean),"
  echo ".B compaction.md"
  echo "(reduction, tolerances, quantization, compression),"
  echo ".B safety.md"
  echo "(what the tool reads, writes and deletes),"
  echo ".B design.md"
  echo "and"
  echo ".BR benchmarks.md ."
} >"$out"
