#!/usr/bin/env bash
# The one formatting rule (.clang-format): every C and C++ source under lib/, cli/ and tests/ is as
# clang-format writes it. Prints the files that are not and exits 1; `--fix` rewrites them instead.
# Usage: check_format.sh [--fix]
set -euo pipefail
cd "$(dirname "$0")/.."
format=$(command -v clang-format || command -v clang-format-14 || true)
[[ -n $format ]] || { echo "clang-format is not installed (Debian: clang-format)"; exit 1; }
mapfile -t files < <(git ls-files -- lib cli tests | grep -E '\.(c|cpp|h|hpp)$' | grep -v '/node_modules/')
if [[ ${1:-} == --fix ]]; then
  "$format" -i "${files[@]}"
  exit 0
fi
bad=0
for f in "${files[@]}"; do
  if ! "$format" --dry-run --Werror "$f" >/dev/null 2>&1; then echo "not formatted: $f"; bad=$((bad + 1)); fi
done
echo "${#files[@]} files checked, $bad not formatted (scripts/check_format.sh --fix formats them)"
((bad == 0))
