#!/usr/bin/env bash
# Installs the pinned corpus tools (three, @gltf-transform/cli, gltfpack) from the lock file, unless the
# installed copies already match it.
set -euo pipefail
cd "$(dirname "$0")"
current=1
for p in three @gltf-transform/cli gltfpack; do
  want=$(node -e "console.log(require('./package-lock.json').packages['node_modules/$p'].version)")
  have=$(node -e "try{console.log(require('./node_modules/$p/package.json').version)}catch(e){console.log('')}")
  [[ "$want" == "$have" ]] || current=0
done
if ((!current)); then
  npm ci --no-audit --no-fund --loglevel=error
fi
echo "corpus tools ready"
