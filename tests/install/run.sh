#!/usr/bin/env bash
# Installs the build into a temporary prefix, then configures, builds and runs a tiny consumer project
# against it with find_package(retime CONFIG REQUIRED). Also checks the man page, completion and documents landed.
# Usage: run.sh BUILD_DIR SOURCE_DIR SAMPLE
set -euo pipefail
build=$1 source=$2 sample=$3
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cmake --install "$build" --prefix "$work/prefix" >/dev/null
test -x "$work/prefix/bin/gltf-retime"
test -f "$work/prefix/share/bash-completion/completions/gltf-retime"
test -f "$work/prefix/share/man/man1/gltf-retime.1"
test -f "$work/prefix/include/retime/pipeline.hpp"
test -f "$work/prefix/include/retime/impl/compact.hpp"  # the internals the public headers include
"$work/prefix/bin/gltf-retime" --version
# The preview player is compiled into the installed tool: its page is whole with nothing beside it.
"$work/prefix/bin/gltf-retime" preview "$sample" -o "$work/preview.html"
grep -q 'class="retime-player"' "$work/preview.html"
grep -q 'gltf-retime preview player. Bundled: three.js' "$work/preview.html"
test -f "$work/prefix/share/doc/gltf-retime/three.js-LICENSE"
# The documents, installed whole (they link only to each other, which scripts/check_docs.py checks), and the
# man page with its EXIT STATUS section, pointing to them.
for doc in "$source"/docs/*.md "$source"/docs/*.png; do
  cmp -s "$doc" "$work/prefix/share/doc/gltf-retime/$(basename "$doc")" || { echo "not installed: $doc" >&2; exit 1; }
done
grep -q '^\.SH "EXIT STATUS"' "$work/prefix/share/man/man1/gltf-retime.1"
grep -q 'share/doc/gltf-retime' "$work/prefix/share/man/man1/gltf-retime.1"
cmake -S "$source/tests/install/consumer" -B "$work/consumer" -G Ninja -DCMAKE_PREFIX_PATH="$work/prefix" >/dev/null
cmake --build "$work/consumer" >/dev/null
"$work/consumer/consumer" "$sample" "$work/out.glb"
test -s "$work/out.glb"
